// Ground truth of a generated (or annotated) drive, matched to its frames by image path.

#include <navee/core/error.hpp>
#include <navee/core/file_io.hpp>
#include <navee/runtime/drive_io.hpp>

#include <nlohmann/json.hpp>

#include <sstream>

namespace navee::runtime {

namespace {

std::string path_key(const std::filesystem::path& p) {
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(p, ec);
  return (ec ? p.lexically_normal() : canonical).string();
}

}  // namespace

std::map<int64_t, std::map<std::string, std::string>> load_drive_truth(const std::filesystem::path& file,
                                                                      std::span<const CameraFrame> frames) {
  std::map<std::string, int64_t> by_image;
  for (const CameraFrame& f : frames) by_image.emplace(path_key(f.image), f.index);
  std::map<int64_t, std::map<std::string, std::string>> out;
  std::istringstream in(read_text_file(file));
  std::string line;
  for (int64_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      fail("{}:{}: not a JSON object: {}", file.string(), n, e.what());
    }
    if (!j.is_object() || !j.contains("image") || !j["image"].is_string() || !j.contains("labels") ||
        !j["labels"].is_object())
      fail("{}:{}: expected an object with \"image\" (a string) and \"labels\" (an object)", file.string(), n);
    std::filesystem::path image = j["image"].get<std::string>();
    if (image.is_relative()) image = file.parent_path() / image;
    const auto it = by_image.find(path_key(image));
    if (it == by_image.end()) continue;  // a frame the drive does not replay
    auto& labels = out[it->second];
    for (const auto& [key, value] : j["labels"].items()) {
      if (!value.is_string()) fail("{}:{}: labels.{} must be a string", file.string(), n, key);
      labels[key] = value.get<std::string>();
    }
    // Per-ROI truth, in the frames CSV's ROI order: the k-th ROI of a task is its key task#k (task for
    // the first), as the runtime numbers a task's results; it overrides the frame-level label.
    if (j.contains("rois")) {
      if (!j["rois"].is_array()) fail("{}:{}: \"rois\" must be an array", file.string(), n);
      std::map<std::string, int> seen;
      for (const auto& roi : j["rois"]) {
        if (!roi.is_object() || !roi.contains("task") || !roi["task"].is_string() || !roi.contains("label") ||
            !roi["label"].is_string())
          fail("{}:{}: every entry of \"rois\" needs \"task\" and \"label\" strings", file.string(), n);
        const std::string task = roi["task"].get<std::string>();
        const int k = seen[task]++;
        labels[k == 0 ? task : task + "#" + std::to_string(k)] = roi["label"].get<std::string>();
      }
    }
  }
  return out;
}

}  // namespace navee::runtime
