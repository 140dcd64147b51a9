// COCO-format annotations (CODA ships them) -> manifest records, through a category -> task/label
// mapping. JSON has no useful line numbers once parsed, so problems name the annotation or image id
// instead ("FILE (annotation 17): ..."). Record ids are stable across re-imports:
//   object mode:   "<task>/<image key>/<annotation id>"     presence mode: "<task>/<image key>"
// where the image key is the image's file_name without its extension (its image id when it has no
// file_name). The task is part of the id because one annotation can feed several tasks (a cyclist is
// "yes" for the cyclist task and "no" for the pedestrian task), and ids must be unique in a manifest.

#include "io/manifest_support.hpp"

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

namespace navee {
namespace {

using nlohmann::json;

// COCO ids are integers; some exporters write strings. Either becomes the key; anything else is a problem.
std::optional<std::string> id_text(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) return std::nullopt;
  if (it->is_number_integer()) return it->dump();
  if (it->is_string() && !it->get<std::string>().empty()) return it->get<std::string>();
  return std::nullopt;
}

const json& array_member(const json& root, const char* key, const std::filesystem::path& file) {
  const auto it = root.find(key);
  if (it == root.end() || !it->is_array()) fail("{}: expected a top-level \"{}\" array (COCO format)", file.string(), key);
  return *it;
}

struct Image {
  std::string id;
  std::string key;  // file_name without extension
  std::filesystem::path path;
  bool checked = false;  // its file's existence was looked up (and, when missing, reported once)
  bool usable = true;
};

struct Annotation {
  std::string id;
  Image* image = nullptr;
  std::string image_id;
  std::string category;
  std::optional<BoundingBox> box;
  std::string box_problem;  // why the bbox cannot be used, empty when it can
};

std::optional<BoundingBox> read_bbox(const json& a, std::string& why) {
  const auto it = a.find("bbox");
  if (it == a.end()) {
    why = "missing \"bbox\"";
    return std::nullopt;
  }
  if (!it->is_array() || it->size() != 4) {
    why = "\"bbox\" must be [x, y, width, height]";
    return std::nullopt;
  }
  double v[4] = {};
  for (size_t i = 0; i < 4; ++i) {
    if (!(*it)[i].is_number()) {
      why = fmt::format("\"bbox\"[{}] is not a number", i);
      return std::nullopt;
    }
    v[i] = (*it)[i].get<double>();
  }
  BoundingBox box{v[0], v[1], v[2], v[3]};
  why = box_problem(box);
  return box;
}

bool used_in_object_mode(const CocoMapping& mapping, const std::string& category) {
  for (const auto& t : mapping.tasks) {
    if (t.mode == CocoTaskMapping::Mode::Object && t.object_labels.count(category) != 0) return true;
  }
  return false;
}

}  // namespace

Manifest import_coco(const std::filesystem::path& file, const CocoMapping& mapping, const ImportOptions& options) {
  validate_split_fractions(options.split_fractions);
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open the COCO annotations", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  json root;
  try {
    root = json::parse(text.str());
  } catch (const json::exception& e) {
    fail("{}: not valid JSON ({})", file.string(), e.what());
  }
  if (!root.is_object()) fail("{}: expected a JSON object with images, annotations and categories", file.string());

  Manifest manifest;
  manifest.path = file;
  io_detail::ProblemLog log(manifest, options.strict);
  const std::filesystem::path root_dir = options.image_root.empty() ? file.parent_path() : options.image_root;

  std::map<std::string, std::string> categories;  // id -> name
  size_t index = 0;
  for (const json& c : array_member(root, "categories", file)) {
    const std::string position = fmt::format("categories[{}]", index++);
    const auto id = c.is_object() ? id_text(c, "id") : std::nullopt;
    const auto name = c.is_object() ? c.find("name") : c.end();
    if (!id || name == c.end() || !name->is_string() || name->get<std::string>().empty()) {
      log.add(file, 0, id ? "category " + *id : position, "a category needs an id and a non-empty name");
      continue;
    }
    if (!categories.emplace(*id, name->get<std::string>()).second) log.add(file, 0, "category " + *id, "duplicate category id");
  }
  for (const auto& t : mapping.tasks) {
    std::vector<std::string> wanted;
    for (const auto& [category, label] : t.object_labels) wanted.push_back(category);
    for (const auto& category : t.presence_categories) wanted.push_back(category);
    for (const auto& category : wanted) {
      bool found = false;
      for (const auto& [id, name] : categories) found = found || name == category;
      if (!found) {
        log.add(mapping.source.empty() ? file : mapping.source, 0, "task " + t.task, fmt::format("category '{}' is not among the categories of {}", category, file.string()));
      }
    }
  }

  std::map<std::string, Image> images;  // image id -> image
  std::vector<Image*> image_order;
  index = 0;
  for (const json& i : array_member(root, "images", file)) {
    const std::string position = fmt::format("images[{}]", index++);
    const auto id = i.is_object() ? id_text(i, "id") : std::nullopt;
    if (!id) {
      log.add(file, 0, position, "an image entry needs an integer or string \"id\"");
      continue;
    }
    const auto name = i.find("file_name");
    if (name == i.end() || !name->is_string() || name->get<std::string>().empty()) {
      log.add(file, 0, "image " + *id, "missing or empty \"file_name\"");
      continue;
    }
    Image image;
    image.id = *id;
    const std::filesystem::path relative{name->get<std::string>()};
    image.key = (relative.parent_path() / relative.stem()).generic_string();
    if (image.key.empty()) image.key = *id;
    image.path = io_detail::resolve_image(root_dir, name->get<std::string>());
    const auto [it, fresh] = images.emplace(*id, std::move(image));
    if (!fresh) {
      log.add(file, 0, "image " + *id, "duplicate image id");
      continue;
    }
    image_order.push_back(&it->second);
  }

  std::vector<Annotation> annotations;
  std::map<std::string, int> annotation_ids;
  index = 0;
  for (const json& a : array_member(root, "annotations", file)) {
    ++manifest.lines_read;
    const std::string position = fmt::format("annotations[{}]", index++);
    const auto id = a.is_object() ? id_text(a, "id") : std::nullopt;
    if (!id) {
      log.add(file, 0, position, "an annotation needs an integer or string \"id\"");
      continue;
    }
    const std::string where = "annotation " + *id;
    if (annotation_ids[*id]++ != 0) {
      log.add(file, 0, where, "duplicate annotation id");
      continue;
    }
    Annotation ann;
    ann.id = *id;
    const auto image_id = id_text(a, "image_id");
    const auto image = image_id ? images.find(*image_id) : images.end();
    if (image == images.end()) {
      log.add(file, 0, where, image_id ? fmt::format("image_id {} is not among the images", *image_id) : "missing \"image_id\"");
      continue;
    }
    ann.image = &image->second;
    ann.image_id = *image_id;
    const auto category_id = id_text(a, "category_id");
    const auto category = category_id ? categories.find(*category_id) : categories.end();
    if (category == categories.end()) {
      log.add(file, 0, where,
              category_id ? fmt::format("category_id {} is not among the categories", *category_id) : "missing \"category_id\"");
      continue;
    }
    ann.category = category->second;
    ann.box = read_bbox(a, ann.box_problem);
    // A bad box matters only where the box is used (object mode); presence mode needs the category alone.
    if (!ann.box_problem.empty() && used_in_object_mode(mapping, ann.category)) log.add(file, 0, where, ann.box_problem);
    annotations.push_back(std::move(ann));
  }

  // Missing files are reported once per image that some record would use.
  const auto image_usable = [&](Image* image) {
    if (!options.check_images || image->checked) return image->usable;
    image->checked = true;
    std::error_code ec;
    image->usable = std::filesystem::is_regular_file(image->path, ec);
    if (!image->usable) log.add(file, 0, "image " + image->id, fmt::format("image {} not found", image->path.string()));
    return image->usable;
  };

  io_detail::RecordChecks checks(false, nullptr);
  const auto add = [&](ManifestRecord record, const std::string& where) {
    const std::vector<std::string> why = checks.problems(record);
    for (const std::string& reason : why) log.add(file, 0, where, reason);
    if (!why.empty()) return;
    record.split = split_for_id(record.id, options.split_fractions, options.split_seed);
    checks.keep(record);
    manifest.records.push_back(std::move(record));
  };

  for (const CocoTaskMapping& t : mapping.tasks) {
    if (t.mode == CocoTaskMapping::Mode::Object) {
      for (const Annotation& a : annotations) {
        const auto label = t.object_labels.find(a.category);
        if (label == t.object_labels.end()) {
          ++manifest.skipped["category not in the mapping (" + t.task + ")"];
          continue;
        }
        if (!a.box_problem.empty() || !image_usable(a.image)) continue;  // already reported
        if (a.box->width < mapping.min_box_size || a.box->height < mapping.min_box_size) {
          ++manifest.skipped["box smaller than min_box_size (" + t.task + ")"];
          continue;
        }
        ManifestRecord r;
        r.id = fmt::format("{}/{}/{}", t.task, a.image->key, a.id);
        r.image = a.image->path;
        r.box = a.box;
        r.task = t.task;
        r.label = label->second;
        add(std::move(r), "annotation " + a.id);
      }
    } else {
      std::map<const Image*, bool> present;
      for (const Annotation& a : annotations) {
        for (const auto& c : t.presence_categories) {
          if (a.category == c) present[a.image] = true;
        }
      }
      for (Image* image : image_order) {
        if (!image_usable(image)) continue;
        ManifestRecord r;
        r.id = fmt::format("{}/{}", t.task, image->key);
        r.image = image->path;
        r.task = t.task;
        r.label = present.count(image) != 0 ? t.label_present : t.label_absent;
        add(std::move(r), "image " + image->id);
      }
    }
  }
  return manifest;
}

}  // namespace navee
