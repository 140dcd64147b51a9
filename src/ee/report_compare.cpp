#include <navee/ee/report.hpp>

namespace navee {

namespace {

// The confidence baseline reads each sample's top label probability per layer; generate-mode scoring
// records only the matched answer, so there is nothing to threshold. Returns why it cannot run, or "".
std::string why_no_confidence(const Profile& p, const ProfileTask& task) {
  if (task.scoring == "generate") return "skipped: generate-mode scoring records no label probabilities";
  bool any = false;
  for (const auto& s : p.samples) {
    if (s.task != task.id) continue;
    if (s.label_probs.empty()) return "skipped: the task's samples carry no label probabilities";
    any = true;
  }
  return any ? "" : "skipped: the task has no samples";
}

}  // namespace

bool confidence_skipped(const TaskComparison& c) { return c.confidence.exit_layer == 0; }

std::vector<TaskComparison> compare_policies(const Profile& p, const SelectionOptions& navee_policy) {
  std::vector<TaskComparison> out;
  out.reserve(p.tasks.size());
  for (const auto& task : p.tasks) {
    TaskComparison c;
    c.task = task.id;
    c.navee = select_exit(p, task.id, navee_policy);

    SelectionOptions fraction = navee_policy;
    fraction.policy = SelectionPolicy::Fraction;
    c.fraction = select_exit(p, task.id, fraction);

    if (const std::string why = why_no_confidence(p, task); why.empty()) {
      SelectionOptions confidence = navee_policy;
      confidence.policy = SelectionPolicy::Confidence;
      c.confidence = select_exit(p, task.id, confidence);
    } else {
      c.confidence.task = task.id;
      c.confidence.policy = SelectionPolicy::Confidence;
      c.confidence.exit_layer = 0;
      c.confidence.selected_on = "none";
      c.confidence.detail = why;
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace navee
