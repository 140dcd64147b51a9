// SafetensorsModel: the weights of a Hugging Face folder, one file or shards listed by
// model.safetensors.index.json. The index is trusted for nothing: every shard name must be a plain file of
// the folder, and the index and the shards must agree on where every tensor lives.

#include <navee/hf/safetensors.hpp>

#include <navee/core/error.hpp>
#include <navee/core/file_io.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>

namespace navee::hf {
namespace {

using nlohmann::json;

constexpr const char* kIndexName = "model.safetensors.index.json";
constexpr const char* kSingleName = "model.safetensors";

// A shard reference must stay inside the folder: no separators, no "." or "..".
bool plain_file_name(const std::string& s) {
  return !s.empty() && s != "." && s != ".." && s.find('/') == std::string::npos &&
         s.find('\\') == std::string::npos && s.find('\0') == std::string::npos;
}

}  // namespace

SafetensorsModel SafetensorsModel::open(const std::filesystem::path& dir) {
  SafetensorsModel m;
  m.dir_ = dir;
  const auto index_path = dir / kIndexName;
  const auto single_path = dir / kSingleName;

  // name -> shard file name, from the index (sharded) or implied (single file)
  std::map<std::string, std::string> placement;
  if (std::filesystem::exists(index_path)) {
    m.sharded_ = true;
    json index;
    try {
      index = json::parse(read_text_file(index_path, 256u << 20));
    } catch (const json::exception& e) {
      fail("{}: not valid JSON: {}", index_path.string(), e.what());
    }
    if (!index.is_object()) fail("{}: expected a JSON object with a 'weight_map'", index_path.string());
    const auto wm = index.find("weight_map");
    if (wm == index.end() || !wm->is_object())
      fail("{}: 'weight_map' is missing or not an object (tensor name -> shard file)", index_path.string());
    if (wm->empty()) fail("{}: 'weight_map' is empty", index_path.string());
    std::map<std::string, std::shared_ptr<const SafetensorsFile>> shards;
    for (const auto& [name, shard] : wm->items()) {
      if (!shard.is_string())
        fail("{}: weight_map['{}'] is a JSON {}, expected a shard file name", index_path.string(), name, shard.type_name());
      const std::string file = shard.get<std::string>();
      if (!plain_file_name(file))
        fail("{}: weight_map['{}'] = '{}' is not a file name inside the folder", index_path.string(), name, file);
      placement[name] = file;
      if (shards.count(file) == 0) {
        const auto path = dir / file;
        if (!std::filesystem::is_regular_file(path))
          fail("{}: weight_map['{}'] names shard '{}', which does not exist in {}", index_path.string(), name, file,
               dir.string());
        shards[file] = SafetensorsFile::open(path);
      }
    }
    for (auto& [file, f] : shards) m.files_.push_back(f);
    // Both directions: what the index places in a shard is there, and a shard holds nothing the index
    // puts elsewhere or forgets (a stale shard from another checkpoint would otherwise go unnoticed).
    for (const auto& [name, file] : placement) {
      const auto& f = shards.at(file);
      const StTensor* t = f->find(name);
      if (t == nullptr)
        fail("{}: weight_map places tensor '{}' in '{}', which does not hold it", index_path.string(), name, file);
      m.index_[name] = t;
    }
    for (const auto& [file, f] : shards) {
      for (const StTensor& t : f->tensors()) {
        const auto it = placement.find(t.name);
        if (it == placement.end())
          fail("{}: shard '{}' holds tensor '{}', which the weight_map does not list", index_path.string(), file, t.name);
        if (it->second != file)
          fail("{}: shard '{}' holds tensor '{}', which the weight_map places in '{}'", index_path.string(), file,
               t.name, it->second);
      }
    }
  } else if (std::filesystem::exists(single_path)) {
    const auto f = SafetensorsFile::open(single_path);
    m.files_.push_back(f);
    for (const StTensor& t : f->tensors()) m.index_[t.name] = &t;
  } else {
    fail("{}: no {} or {} (a Hugging Face model folder with safetensors weights was expected)", dir.string(),
         kIndexName, kSingleName);
  }

  for (const auto& [name, t] : m.index_) m.tensors_.push_back(t);
  std::sort(m.tensors_.begin(), m.tensors_.end(), [](const StTensor* a, const StTensor* b) { return a->name < b->name; });
  return m;
}

const StTensor* SafetensorsModel::find(std::string_view name) const {
  const auto it = index_.find(std::string(name));
  return it == index_.end() ? nullptr : it->second;
}

const StTensor& SafetensorsModel::require(std::string_view name) const {
  const StTensor* t = find(name);
  if (t == nullptr) fail("{}: tensor '{}' is missing from the safetensors weights", dir_.string(), name);
  return *t;
}

}  // namespace navee::hf
