// Problems and the per-record checks shared by the manifest loader and the importers.

#include "io/manifest_support.hpp"

#include <navee/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <system_error>

namespace navee {

std::string box_problem(const BoundingBox& box) {
  const std::pair<const char*, double> parts[] = {{"x", box.x}, {"y", box.y}, {"width", box.width}, {"height", box.height}};
  for (const auto& [name, value] : parts) {
    if (!std::isfinite(value)) return fmt::format("box {} is not a finite number", name);
  }
  if (box.x < 0 || box.y < 0) return fmt::format("box corner ({}, {}) lies left of or above the image", box.x, box.y);
  if (box.width <= 0 || box.height <= 0) {
    return fmt::format("box size {} x {} is not positive", box.width, box.height);
  }
  return {};
}

std::string format_problem(const ManifestProblem& p) {
  std::string where = p.file.string();
  if (p.line > 0) where += fmt::format(":{}", p.line);
  if (!p.record_id.empty()) where += fmt::format(" ({})", p.record_id);
  return fmt::format("{}: {}", where, p.message);
}

std::string format_problems(std::span<const ManifestProblem> problems, int max_lines) {
  if (problems.empty()) return {};
  std::string out = fmt::format("{} problem{} in {}:\n", problems.size(), problems.size() == 1 ? "" : "s",
                                problems.front().file.string());
  const size_t shown = std::min(problems.size(), static_cast<size_t>(std::max(max_lines, 0)));
  for (size_t i = 0; i < shown; ++i) out += "  " + format_problem(problems[i]) + "\n";
  if (shown < problems.size()) out += fmt::format("  ... and {} more\n", problems.size() - shown);
  return out;
}

namespace io_detail {

void ProblemLog::add(const std::filesystem::path& file, int line, std::string record_id, std::string message) {
  ManifestProblem problem{file, line, std::move(record_id), std::move(message)};
  if (strict_) throw Error(format_problem(problem) + " (strict: the first problem is fatal)");
  manifest_.problems.push_back(std::move(problem));
}

std::filesystem::path resolve_image(const std::filesystem::path& root, std::string_view image) {
  const std::filesystem::path p{std::string(image)};
  if (p.is_absolute() || root.empty()) return p.lexically_normal();
  return (root / p).lexically_normal();
}

std::vector<std::string> RecordChecks::problems(const ManifestRecord& r) const {
  std::vector<std::string> out;
  if (ids_.count(r.id) != 0) out.push_back(fmt::format("duplicate id '{}' (an earlier record has it)", r.id));
  if (r.box) {
    if (std::string why = box_problem(*r.box); !why.empty()) out.push_back(std::move(why));
  }
  if (check_images_ && !r.image.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(r.image, ec)) out.push_back(fmt::format("image {} not found", r.image.string()));
  }
  if (known_labels_ != nullptr && !known_labels_->empty() && !r.task.empty()) {
    const auto task = std::find_if(known_labels_->begin(), known_labels_->end(),
                                   [&](const auto& entry) { return entry.first == r.task; });
    if (task == known_labels_->end()) {
      std::string known;
      for (const auto& entry : *known_labels_) known += (known.empty() ? "" : ", ") + entry.first;
      out.push_back(fmt::format("unknown task '{}' (known: {})", r.task, known));
    } else if (!r.label.empty() && std::find(task->second.begin(), task->second.end(), r.label) == task->second.end()) {
      out.push_back(fmt::format("task '{}' has no label '{}' (labels: {})", r.task, r.label, fmt::join(task->second, ", ")));
    }
  }
  return out;
}

}  // namespace io_detail
}  // namespace navee
