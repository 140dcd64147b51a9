// select_exit: a task's profile, a policy and its options -> the exit layer and what it costs and saves.

#include <navee/core/error.hpp>
#include <navee/ee/selection.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace navee {

namespace {

constexpr std::array<std::pair<SelectionPolicy, std::string_view>, 5> kPolicyNames{{
    {SelectionPolicy::Paper, "paper"},
    {SelectionPolicy::Tolerance, "tolerance"},
    {SelectionPolicy::Risk, "risk"},
    {SelectionPolicy::Fraction, "fraction"},
    {SelectionPolicy::Confidence, "confidence"},
}};

void check_options(const SelectionOptions& o) {
  const auto share = [](double v, const char* name) {
    if (!(v >= 0.0 && v <= 1.0)) fail("selection: {} = {}, expected 0 <= {} <= 1", name, v, name);
  };
  share(o.epsilon, "epsilon");
  share(o.fraction, "fraction");
  share(o.tau, "tau");
  if (!(o.delta > 0.0 && o.delta < 1.0)) fail("selection: delta = {}, expected 0 < delta < 1", o.delta);
  if (o.n_answer_tokens < 0) fail("selection: n_answer_tokens = {}, expected >= 0", o.n_answer_tokens);
}

// The task's samples on one split, checked for what the per-sample policies index.
std::vector<const SampleResult*> task_samples(const Profile& p, const ProfileTask& task, SplitSelection split) {
  std::vector<const SampleResult*> out;
  for (const SampleResult& s : p.samples) {
    if (s.task != task.id || !split_selected(split, s.split)) continue;
    if (s.predicted.size() != static_cast<size_t>(p.n_layers) || s.label < 0 ||
        static_cast<size_t>(s.label) >= task.labels.size())
      fail("profile sample {} ('{}') of task '{}': predictions or label do not match the profile's {} layers and "
           "{} labels",
           s.index, s.id, task.id, p.n_layers, task.labels.size());
    out.push_back(&s);
  }
  return out;
}

bool right_at(const SampleResult& s, int exit_layer) { return s.predicted[static_cast<size_t>(exit_layer - 1)] == s.label; }

// losses[l-1]: calibration samples the full model gets right and exit l gets wrong.
std::vector<int64_t> calibration_losses(const std::vector<const SampleResult*>& samples, int n_layers) {
  std::vector<int64_t> losses(static_cast<size_t>(n_layers), 0);
  for (const SampleResult* s : samples) {
    if (!right_at(*s, n_layers)) continue;
    for (int l = 1; l <= n_layers; ++l)
      if (!right_at(*s, l)) ++losses[static_cast<size_t>(l - 1)];
  }
  return losses;
}

// The first layer whose top label probability reaches tau (else the last). Probabilities are floats: tau
// is compared at their precision, so that a stored 0.9f reaches tau = 0.9.
int confident_exit(const SampleResult& s, size_t n_labels, int n_layers, double tau) {
  const auto threshold = static_cast<float>(tau);
  for (int l = 1; l <= n_layers; ++l) {
    const auto row = std::span<const float>(s.label_probs).subspan(static_cast<size_t>(l - 1) * n_labels, n_labels);
    if (*std::max_element(row.begin(), row.end()) >= threshold) return l;
  }
  return n_layers;
}

void select_on_train(const Profile& p, const ProfileTask& task, const SelectionOptions& o, SelectionResult& r) {
  const LayerCounts train = count_layers(p, task.id, SplitSelection::Train);
  const int L = p.n_layers;
  r.selected_on = "train";
  r.n_select = train.n;
  r.exit_layer = o.policy == SelectionPolicy::Paper ? paper_exit(train.correct, train.n)
                                                    : tolerance_exit(train.correct, train.n, o.epsilon);
  r.select_accuracy = train.accuracy(r.exit_layer);
  r.full_select_accuracy = train.accuracy(L);
  const double target = o.policy == SelectionPolicy::Paper ? r.full_select_accuracy : r.full_select_accuracy - o.epsilon;
  if (train.n == 0)
    r.detail = "no train samples: full depth";
  else if (r.exit_layer < L)
    r.detail = fmt::format("Acc_train({}) = {:.4f} >= {:.4f}", r.exit_layer, r.select_accuracy, target);
  else
    r.detail = fmt::format("no layer below {} reaches {:.4f}", L, target);
}

void select_by_risk(const Profile& p, const ProfileTask& task, const SelectionOptions& o, SelectionResult& r) {
  const int L = p.n_layers;
  const auto samples = task_samples(p, task, SplitSelection::Calibration);
  const auto n = static_cast<int64_t>(samples.size());
  const std::vector<int64_t> losses = calibration_losses(samples, L);
  r.selected_on = "calibration";
  r.n_select = n;
  r.exit_layer = risk_exit(losses, n, o.epsilon, o.delta);
  const LayerCounts calib = count_layers(p, task.id, SplitSelection::Calibration);
  r.select_accuracy = calib.accuracy(r.exit_layer);
  r.full_select_accuracy = calib.accuracy(L);
  const auto ucb = [&](int l) { return binomial_upper_bound(losses[static_cast<size_t>(l - 1)], n, o.delta); };
  if (n == 0)
    r.detail = "no calibration samples: full depth";
  else if (r.exit_layer < L)
    r.detail = fmt::format("UCB(loss) at {} = {:.4f} <= {}", r.exit_layer, ucb(r.exit_layer), o.epsilon);
  else if (L > 1)
    r.detail = fmt::format("UCB(loss) at {} = {:.4f} > {}: full depth", L - 1, ucb(L - 1), o.epsilon);
  else
    r.detail = "one layer: full depth";
}

void select_by_confidence(const Profile& p, const ProfileTask& task, const SelectionOptions& o, SelectionResult& r) {
  const int L = p.n_layers;
  const size_t n_labels = task.labels.size();
  const auto samples = task_samples(p, task, SplitSelection::Test);
  for (const SampleResult* s : samples)
    if (task.scoring == "generate" || n_labels == 0 || s->label_probs.size() != static_cast<size_t>(L) * n_labels)
      fail("confidence policy: task '{}' has no label probabilities (sample {} '{}', scoring {}); it needs "
           "first-token or sequence scoring",
           task.id, s->index, s->id, task.scoring);
  r.selected_on = "none";
  if (samples.empty()) {
    r.exit_layer = L;
    r.mean_exit_layer = L;
    r.expected_latency_ms = expected_latency_ms(p, L, o.n_answer_tokens);
    r.detail = fmt::format("tau = {}: no test samples", o.tau);
    return;
  }
  int64_t right = 0;
  double layer_sum = 0, latency_sum = 0;
  int deepest = 1;
  for (const SampleResult* s : samples) {
    const int l = confident_exit(*s, n_labels, L, o.tau);
    right += right_at(*s, l) ? 1 : 0;
    layer_sum += l;
    latency_sum += expected_latency_ms(p, l, o.n_answer_tokens);
    deepest = std::max(deepest, l);
  }
  const auto n = static_cast<double>(samples.size());
  r.exit_layer = deepest;
  r.mean_exit_layer = layer_sum / n;
  r.test_accuracy = static_cast<double>(right) / n;
  r.expected_latency_ms = latency_sum / n;
  r.detail = fmt::format("tau = {}: mean exit {:.2f}, deepest {}", o.tau, r.mean_exit_layer, deepest);
}

}  // namespace

std::string_view selection_policy_name(SelectionPolicy p) {
  for (const auto& [policy, name] : kPolicyNames)
    if (policy == p) return name;
  return "paper";
}

std::optional<SelectionPolicy> selection_policy_from_name(std::string_view name) {
  for (const auto& [policy, known] : kPolicyNames)
    if (known == name) return policy;
  return std::nullopt;
}

SelectionResult select_exit(const Profile& p, std::string_view task_id, const SelectionOptions& options) {
  check_options(options);
  const ProfileTask& task = find_profile_task(p, task_id);
  if (p.n_layers < 1) fail("profile: n_layers is {}, expected >= 1", p.n_layers);
  const int L = p.n_layers;

  SelectionResult r;
  r.task = task.id;
  r.policy = options.policy;
  switch (options.policy) {
    case SelectionPolicy::Paper:
    case SelectionPolicy::Tolerance: select_on_train(p, task, options, r); break;
    case SelectionPolicy::Risk: select_by_risk(p, task, options, r); break;
    case SelectionPolicy::Fraction:
      r.selected_on = "none";
      r.exit_layer = fraction_exit(L, options.fraction);
      r.detail = fmt::format("ceil({} x {}) = {}", options.fraction, L, r.exit_layer);
      break;
    case SelectionPolicy::Confidence: select_by_confidence(p, task, options, r); break;
  }

  const LayerCounts test = count_layers(p, task.id, SplitSelection::Test);
  r.n_test = test.n;
  r.full_test_accuracy = test.accuracy(L);
  r.full_latency_ms = expected_latency_ms(p, L, options.n_answer_tokens);
  if (options.policy != SelectionPolicy::Confidence) {
    r.mean_exit_layer = r.exit_layer;
    r.test_accuracy = test.accuracy(r.exit_layer);
    r.expected_latency_ms = expected_latency_ms(p, r.exit_layer, options.n_answer_tokens);
  }
  return r;
}

}  // namespace navee
