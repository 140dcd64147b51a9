// Per-task, per-layer counts derived from a profile's samples, and the small lookups around them.

#include <navee/core/error.hpp>
#include <navee/ee/profile.hpp>

#include <fmt/format.h>

namespace navee {

namespace {

std::string known_task_ids(const Profile& p) {
  std::string ids;
  for (const ProfileTask& t : p.tasks) ids += (ids.empty() ? "" : ", ") + t.id;
  return ids.empty() ? "(none)" : ids;
}

size_t layer_slot(int exit_layer, size_t n_layers, const std::string& task) {
  if (exit_layer < 1 || static_cast<size_t>(exit_layer) > n_layers)
    fail("task '{}': exit layer {} outside 1..{}", task, exit_layer, n_layers);
  return static_cast<size_t>(exit_layer - 1);
}

}  // namespace

const ProfileTask& find_profile_task(const Profile& p, std::string_view task_id) {
  for (const ProfileTask& t : p.tasks)
    if (t.id == task_id) return t;
  fail("profile has no task '{}' (known: {})", task_id, known_task_ids(p));
}

std::string_view split_selection_name(SplitSelection s) {
  switch (s) {
    case SplitSelection::Train: return "train";
    case SplitSelection::Calibration: return "calibration";
    case SplitSelection::Test: return "test";
    case SplitSelection::All: return "all";
  }
  return "all";
}

bool split_selected(SplitSelection s, Split split) {
  switch (s) {
    case SplitSelection::Train: return split == Split::Train;
    case SplitSelection::Calibration: return split == Split::Calibration;
    case SplitSelection::Test: return split == Split::Test;
    case SplitSelection::All: return true;
  }
  return false;
}

double LayerCounts::accuracy(int exit_layer) const {
  const size_t i = layer_slot(exit_layer, correct.size(), task);
  return n == 0 ? 0.0 : static_cast<double>(correct[i]) / static_cast<double>(n);
}

double LayerCounts::mean_confidence(int exit_layer) const {
  const size_t i = layer_slot(exit_layer, true_label_prob.size(), task);
  return n == 0 ? 0.0 : true_label_prob[i] / static_cast<double>(n);
}

LayerCounts count_layers(const Profile& p, std::string_view task_id, SplitSelection split) {
  const ProfileTask& task = find_profile_task(p, task_id);
  if (p.n_layers < 1) fail("profile: n_layers is {}, expected >= 1", p.n_layers);
  const auto n_layers = static_cast<size_t>(p.n_layers);
  const size_t n_labels = task.labels.size();

  LayerCounts c;
  c.task = task.id;
  c.split = split;
  c.correct.assign(n_layers, 0);
  c.true_label_prob.assign(n_layers, 0.0);
  for (const SampleResult& s : p.samples) {
    if (s.task != task.id || !split_selected(split, s.split)) continue;
    // Profiles made in memory skip the loader's validation: check what is indexed here.
    if (s.predicted.size() != n_layers)
      fail("profile sample {} ('{}'): {} predictions, expected n_layers = {}", s.index, s.id, s.predicted.size(),
           n_layers);
    if (s.label < 0 || static_cast<size_t>(s.label) >= n_labels)
      fail("profile sample {} ('{}'): label {} outside 0..{} of task '{}'", s.index, s.id, s.label,
           static_cast<int64_t>(n_labels) - 1, task.id);
    const bool has_probs = !s.label_probs.empty();
    if (has_probs && s.label_probs.size() != n_layers * n_labels)
      fail("profile sample {} ('{}'): {} label probabilities, expected n_layers x labels = {}", s.index, s.id,
           s.label_probs.size(), n_layers * n_labels);
    ++c.n;
    for (size_t l = 0; l < n_layers; ++l) {
      if (s.predicted[l] == s.label) ++c.correct[l];
      if (has_probs) c.true_label_prob[l] += s.label_probs[l * n_labels + static_cast<size_t>(s.label)];
    }
  }
  return c;
}

}  // namespace navee
