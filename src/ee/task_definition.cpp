// Lookups on loaded task definitions.

#include <navee/core/error.hpp>
#include <navee/ee/task.hpp>

namespace navee {

int TaskDefinition::label_index(std::string_view name) const {
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> TaskDefinition::label_names() const {
  std::vector<std::string> names;
  for (const auto& l : labels) names.push_back(l.name);
  return names;
}

ManifestLoadOptions::KnownLabels known_labels(std::span<const TaskDefinition> tasks) {
  ManifestLoadOptions::KnownLabels known;
  for (const auto& t : tasks) known.emplace_back(t.id, t.label_names());
  return known;
}

const TaskDefinition& find_task(std::span<const TaskDefinition> tasks, std::string_view id) {
  for (const auto& task : tasks)
    if (task.id == id) return task;
  std::string known;
  for (const auto& task : tasks) known += fmt::format("{}{}", known.empty() ? "" : ", ", task.id);
  fail("unknown task '{}' (the task files define: {})", id, known.empty() ? "none" : known);
}

}  // namespace navee
