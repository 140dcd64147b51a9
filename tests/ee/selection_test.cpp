// Exit selection: the rules on crafted count tables (the paper's worked example among them), the binomial
// bound against an independent brute-force computation, select_exit on crafted profiles, and Lat(l).

#include "support/error_text.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/selection.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace navee {
namespace {

using test::error_of;

// ---- the rules on bare counts ----

// Nav-EE's worked example: L = 12, the full model 85 %, layer 9 the first to reach it (layer 10 above it,
// layer 11 below: accuracy is not monotone in depth).
const std::vector<int64_t> kPaperExample = {50, 55, 60, 65, 70, 75, 80, 84, 85, 86, 84, 85};

TEST(SelectionRules, PaperWorkedExampleExitsAtNine) { EXPECT_EQ(paper_exit(kPaperExample, 100), 9); }

TEST(SelectionRules, PaperRuleEdgeCases) {
  EXPECT_EQ(paper_exit(std::vector<int64_t>{10, 9, 8}, 10), 1);  // the first layer already matches
  EXPECT_EQ(paper_exit(std::vector<int64_t>{1, 2, 3}, 10), 3);   // only full depth reaches full depth
  EXPECT_EQ(paper_exit(std::vector<int64_t>{0, 0, 0}, 0), 3);    // no samples: no evidence, full depth
  EXPECT_EQ(paper_exit(std::vector<int64_t>{7}, 10), 1);
  EXPECT_NE(error_of([] { paper_exit(std::vector<int64_t>{}, 10); }).find("no layers"), std::string::npos);
  EXPECT_NE(error_of([] { paper_exit(std::vector<int64_t>{11, 3}, 10); }).find("correct at layer 1 is 11"),
            std::string::npos);
}

TEST(SelectionRules, ToleranceTradesAccuracyForDepth) {
  EXPECT_EQ(tolerance_exit(kPaperExample, 100, 0.0), 9);    // epsilon 0 is the paper's rule
  EXPECT_EQ(tolerance_exit(kPaperExample, 100, 0.01), 8);   // 84 >= 85 - 1
  EXPECT_EQ(tolerance_exit(kPaperExample, 100, 0.02), 8);
  EXPECT_EQ(tolerance_exit(kPaperExample, 100, 0.05), 7);   // exactly 5 points: within
  EXPECT_EQ(tolerance_exit(kPaperExample, 100, 0.049), 8);  // just short of 80
  EXPECT_EQ(tolerance_exit(kPaperExample, 100, 1.0), 1);
  EXPECT_NE(error_of([] { tolerance_exit(kPaperExample, 100, -0.1); }).find("epsilon"), std::string::npos);
}

TEST(SelectionRules, FractionIsCeilingOfTheShareClamped) {
  EXPECT_EQ(fraction_exit(12, 0.5), 6);
  EXPECT_EQ(fraction_exit(32, 0.44), 15);  // ceil(14.08)
  EXPECT_EQ(fraction_exit(30, 0.1), 3);    // 0.1 * 30 is 3.0000000000000004 in doubles
  EXPECT_EQ(fraction_exit(12, 0.0), 1);
  EXPECT_EQ(fraction_exit(5, 0.01), 1);
  EXPECT_EQ(fraction_exit(12, 1.0), 12);
  EXPECT_NE(error_of([] { fraction_exit(12, 1.5); }).find("fraction = 1.5"), std::string::npos);
  EXPECT_NE(error_of([] { fraction_exit(0, 0.5); }).find("n_layers = 0"), std::string::npos);
}

TEST(SelectionRules, RiskTestsDeepToShallowAndStopsAtTheFirstFailure) {
  const int64_t n = 1000;
  // Layers 9..11 lose almost nothing, layer 8 too much; layers 1..2 would pass again but must not be
  // reached: fixed-sequence testing stops at the first layer it cannot certify.
  const std::vector<int64_t> losses = {0, 0, 400, 300, 200, 150, 100, 80, 10, 5, 0, 0};
  EXPECT_EQ(risk_exit(losses, n, 0.05, 0.1), 9);
  // A looser epsilon certifies layer 8 (8 % lost) but not 7 (10 %); a tighter one stops earlier.
  EXPECT_EQ(risk_exit(losses, n, 0.10, 0.1), 8);
  EXPECT_EQ(risk_exit(losses, n, 0.005, 0.1), 11);
  // The chosen layer is exactly where the bound first exceeds epsilon.
  EXPECT_LE(binomial_upper_bound(10, n, 0.1), 0.05);
  EXPECT_GT(binomial_upper_bound(80, n, 0.1), 0.05);
}

TEST(SelectionRules, RiskNeedsEnoughSamplesToCertify) {
  // With 20 samples and no loss at all, the 90 % bound is 1 - 0.1^(1/20) = 0.109: nothing below L passes
  // epsilon 0.05, however good the layers look.
  const std::vector<int64_t> none(12, 0);
  EXPECT_EQ(risk_exit(none, 20, 0.05, 0.1), 12);
  EXPECT_EQ(risk_exit(none, 20, 0.11, 0.1), 1);
  EXPECT_EQ(risk_exit(none, 0, 0.5, 0.1), 12);  // no calibration samples
  EXPECT_NE(error_of([] { risk_exit(std::vector<int64_t>(3, 0), 20, 0.05, 0.0); }).find("delta = 0"),
            std::string::npos);
  EXPECT_NE(error_of([] { risk_exit(std::vector<int64_t>{0, 21, 0}, 20, 0.05, 0.1); }).find("losses at layer 2 is 21"),
            std::string::npos);
}

// ---- the binomial bound ----

// P(X <= k) for X ~ Binomial(n, p) by summing the probability mass in log space: independent of the
// library's incomplete-beta route, and fine for the small n used here.
double brute_force_cdf(int64_t k, int64_t n, double p) {
  if (p <= 0) return 1;
  if (p >= 1) return k >= n ? 1 : 0;
  double sum = 0;
  for (int64_t i = 0; i <= k; ++i) {
    const double log_term = std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                            i * std::log(p) + (n - i) * std::log1p(-p);
    sum += std::exp(log_term);
  }
  return sum;
}

double brute_force_upper_bound(int64_t k, int64_t n, double delta) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (brute_force_cdf(k, n, mid) > delta ? lo : hi) = mid;
  }
  return hi;
}

TEST(BinomialBound, ClosedFormsAtTheEnds) {
  EXPECT_NEAR(binomial_upper_bound(0, 10, 0.05), 0.2589, 5e-5);
  EXPECT_DOUBLE_EQ(binomial_upper_bound(0, 10, 0.05), 1 - std::pow(0.05, 0.1));
  EXPECT_NEAR(binomial_upper_bound(0, 1000000, 0.1), -std::expm1(std::log(0.1) / 1e6), 1e-15);
  EXPECT_EQ(binomial_upper_bound(10, 10, 0.05), 1.0);
  EXPECT_EQ(binomial_upper_bound(0, 0, 0.05), 1.0);
}

TEST(BinomialBound, MatchesPublishedClopperPearsonValues) {
  // Upper ends of the two-sided 90 % Clopper-Pearson intervals (= one-sided 95 %).
  EXPECT_NEAR(binomial_upper_bound(1, 10, 0.05), 0.3942, 1e-4);
  EXPECT_NEAR(binomial_upper_bound(5, 10, 0.05), 0.7776, 1e-4);
}

TEST(BinomialBound, MatchesBruteForceBisection) {
  struct Case {
    int64_t k, n;
    double delta;
  };
  for (const Case c : {Case{1, 10, 0.05}, Case{5, 10, 0.1}, Case{9, 10, 0.2}, Case{3, 50, 0.05}, Case{20, 100, 0.1},
                       Case{99, 100, 0.01}, Case{1, 2, 0.5}, Case{250, 1000, 0.1}, Case{7, 500, 0.001},
                       Case{1000, 1000000, 0.1}}) {
    const double expected = brute_force_upper_bound(c.k, c.n, c.delta);
    EXPECT_NEAR(binomial_upper_bound(c.k, c.n, c.delta), expected, 1e-9 + 1e-7 * expected)
        << "k=" << c.k << " n=" << c.n << " delta=" << c.delta;
  }
}

TEST(BinomialBound, StableForAMillionTrials) {
  // Near the middle, the normal approximation is accurate to a few 1e-6 at n = 1e6.
  const double z90 = 1.2815515655446004;
  const double bound = binomial_upper_bound(500000, 1000000, 0.1);
  EXPECT_NEAR(bound, 0.5 + z90 * std::sqrt(0.25 / 1e6), 5e-6);
  EXPECT_GT(bound, 0.5);
  const double high = binomial_upper_bound(999999, 1000000, 0.1);
  EXPECT_GT(high, 0.999999);
  EXPECT_LT(high, 1.0);
}

TEST(BinomialBound, IsMonotoneAndAboveTheRate) {
  double previous = 0;
  for (int64_t k = 0; k <= 40; ++k) {
    const double b = binomial_upper_bound(k, 40, 0.1);
    EXPECT_GT(b, previous) << k;
    EXPECT_GE(b, static_cast<double>(k) / 40) << k;
    previous = b;
  }
  // A smaller delta (more confidence) gives a larger bound.
  EXPECT_GT(binomial_upper_bound(3, 40, 0.01), binomial_upper_bound(3, 40, 0.1));
}

TEST(BinomialBound, RejectsNonsense) {
  EXPECT_NE(error_of([] { binomial_upper_bound(11, 10, 0.1); }).find("k = 11 of n = 10"), std::string::npos);
  EXPECT_NE(error_of([] { binomial_upper_bound(-1, 10, 0.1); }).find("k = -1"), std::string::npos);
  EXPECT_NE(error_of([] { binomial_upper_bound(1, 10, 1.0); }).find("delta = 1"), std::string::npos);
  EXPECT_NE(error_of([] { binomial_upper_bound(1, 10, std::nan("")); }).find("delta"), std::string::npos);
}

// ---- select_exit on crafted profiles ----

// Samples for `task` on `split` whose correct counts per layer are `correct` of n: sample i is right at
// exit l exactly when i < correct[l-1].
void add_samples(Profile& p, const std::string& task, Split split, const std::vector<int64_t>& correct, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    SampleResult s;
    s.index = static_cast<int64_t>(p.samples.size());
    s.id = task + "/" + std::to_string(s.index);
    s.task = task;
    s.split = split;
    s.label = static_cast<int>(i % 2);
    for (const int64_t c : correct) {
      const int predicted = i < c ? s.label : 1 - s.label;
      s.predicted.push_back(predicted);
      // Confident in its answer at every layer (only the confidence policy reads this).
      s.label_probs.push_back(predicted == 0 ? 0.95f : 0.05f);
      s.label_probs.push_back(predicted == 0 ? 0.05f : 0.95f);
    }
    p.samples.push_back(std::move(s));
  }
  p.records_total = static_cast<int64_t>(p.samples.size());
}

Profile example_profile() {
  Profile p;
  p.n_layers = 12;
  p.model.n_layers = 12;
  p.tasks = {{"vehicle", {"yes", "no"}, "first-token"}};
  p.shards = {{0, 1}};
  p.latency = {{3, 100, 30, 3}, {6, 100, 60, 6}, {12, 100, 120, 12}};
  add_samples(p, "vehicle", Split::Train, kPaperExample, 100);
  add_samples(p, "vehicle", Split::Test, {30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 39, 40}, 50);
  // Calibration: layers 9..11 lose nothing of the 900 the full model gets right, layer 8 loses 100.
  add_samples(p, "vehicle", Split::Calibration, {0, 0, 0, 0, 0, 0, 0, 800, 900, 900, 900, 900}, 1000);
  return p;
}

TEST(SelectExit, PaperOnTheWorkedExample) {
  const Profile p = example_profile();
  const SelectionResult r = select_exit(p, "vehicle", {});
  EXPECT_EQ(r.task, "vehicle");
  EXPECT_EQ(r.policy, SelectionPolicy::Paper);
  EXPECT_EQ(r.exit_layer, 9);
  EXPECT_EQ(r.mean_exit_layer, 9.0);
  EXPECT_EQ(r.selected_on, "train");
  EXPECT_EQ(r.n_select, 100);
  EXPECT_EQ(r.n_test, 50);
  EXPECT_DOUBLE_EQ(r.select_accuracy, 0.85);
  EXPECT_DOUBLE_EQ(r.full_select_accuracy, 0.85);
  EXPECT_DOUBLE_EQ(r.test_accuracy, 38.0 / 50);
  EXPECT_DOUBLE_EQ(r.full_test_accuracy, 40.0 / 50);
  // Lat(9) interpolates between the measurements at 6 and 12: 100 + 90 + 9.
  EXPECT_DOUBLE_EQ(r.expected_latency_ms, 199.0);
  EXPECT_DOUBLE_EQ(r.full_latency_ms, 232.0);
  EXPECT_NE(r.detail.find("Acc_train(9)"), std::string::npos) << r.detail;
}

TEST(SelectExit, ToleranceAndFraction) {
  const Profile p = example_profile();
  SelectionOptions o;
  o.policy = SelectionPolicy::Tolerance;
  o.epsilon = 0.05;
  SelectionResult r = select_exit(p, "vehicle", o);
  EXPECT_EQ(r.exit_layer, 7);
  EXPECT_DOUBLE_EQ(r.select_accuracy, 0.80);
  EXPECT_DOUBLE_EQ(r.test_accuracy, 36.0 / 50);

  o.policy = SelectionPolicy::Fraction;
  o.fraction = 0.25;
  r = select_exit(p, "vehicle", o);
  EXPECT_EQ(r.exit_layer, 3);
  EXPECT_EQ(r.selected_on, "none");
  EXPECT_EQ(r.n_select, 0);
  EXPECT_DOUBLE_EQ(r.test_accuracy, 32.0 / 50);
  EXPECT_DOUBLE_EQ(r.expected_latency_ms, 133.0);
}

TEST(SelectExit, RiskReadsOnlyTheCalibrationSplit) {
  Profile p = example_profile();
  SelectionOptions o;
  o.policy = SelectionPolicy::Risk;
  o.epsilon = 0.05;
  o.delta = 0.1;
  const SelectionResult r = select_exit(p, "vehicle", o);
  EXPECT_EQ(r.exit_layer, 9);  // layer 8 loses 10 %
  EXPECT_EQ(r.selected_on, "calibration");
  EXPECT_EQ(r.n_select, 1000);
  EXPECT_DOUBLE_EQ(r.select_accuracy, 0.9);
  EXPECT_DOUBLE_EQ(r.test_accuracy, 38.0 / 50);
  EXPECT_NE(r.detail.find("UCB(loss) at 9"), std::string::npos) << r.detail;

  // Wrecking the train and test splits' shallow layers changes nothing.
  for (SampleResult& s : p.samples)
    if (s.split != Split::Calibration) s.predicted[0] = -1;
  EXPECT_EQ(select_exit(p, "vehicle", o).exit_layer, 9);
}

TEST(SelectExit, RiskCountsOnlyWhatTheFullModelGotRight) {
  // Samples the full model gets wrong are no loss, whatever shallow layers say.
  Profile p;
  p.n_layers = 3;
  p.tasks = {{"animal", {"yes", "no"}, "generate"}};
  p.shards = {{0, 1}};
  for (int i = 0; i < 400; ++i) {
    SampleResult s;
    s.index = i;
    s.id = std::to_string(i);
    s.task = "animal";
    s.split = Split::Calibration;
    s.label = 0;
    const bool full_right = i < 200;
    s.predicted = {full_right ? 0 : 1, full_right ? 0 : 1, full_right ? 0 : 1};
    p.samples.push_back(s);
  }
  p.records_total = 400;
  SelectionOptions o;
  o.policy = SelectionPolicy::Risk;
  o.epsilon = 0.01;
  o.delta = 0.1;
  EXPECT_EQ(select_exit(p, "animal", o).exit_layer, 1);  // 0 losses of 400: UCB = 0.0057
}

TEST(SelectExit, ConfidenceExitsPerSample) {
  Profile p;
  p.n_layers = 4;
  p.tasks = {{"pedestrian", {"yes", "no"}, "first-token"}};
  p.shards = {{0, 1}};
  p.latency = {{1, 10, 10, 1}, {4, 10, 40, 4}};
  // Layer rows of (p_yes, p_no).
  const auto sample = [&](int index, Split split, int label, std::vector<int> predicted, std::vector<float> probs) {
    p.samples.push_back({index, "s" + std::to_string(index), "pedestrian", split, label, predicted, probs});
  };
  sample(0, Split::Test, 0, {1, 0, 0, 0}, {0.5f, 0.5f, 0.92f, 0.08f, 0.95f, 0.05f, 0.99f, 0.01f});  // exits at 2, right
  sample(1, Split::Test, 1, {0, 0, 0, 1}, {0.6f, 0.4f, 0.7f, 0.3f, 0.6f, 0.4f, 0.2f, 0.8f});      // never: 4, right
  // 0.9f is a little below the double 0.9: tau is compared at the probabilities' float precision.
  sample(2, Split::Test, 1, {0, 1, 1, 1}, {0.9f, 0.1f, 0.3f, 0.7f, 0.1f, 0.9f, 0.1f, 0.9f});      // exits at 1, wrong
  sample(3, Split::Train, 0, {1, 1, 1, 1}, {0.01f, 0.99f, 0.01f, 0.99f, 0.01f, 0.99f, 0.01f, 0.99f});  // not test
  p.records_total = 4;
  SelectionOptions o;
  o.policy = SelectionPolicy::Confidence;
  o.tau = 0.9;
  const SelectionResult r = select_exit(p, "pedestrian", o);
  EXPECT_EQ(r.exit_layer, 4);
  EXPECT_DOUBLE_EQ(r.mean_exit_layer, (2 + 4 + 1) / 3.0);
  EXPECT_DOUBLE_EQ(r.test_accuracy, 2.0 / 3);
  EXPECT_DOUBLE_EQ(r.full_test_accuracy, 1.0);
  EXPECT_EQ(r.n_test, 3);
  EXPECT_EQ(r.selected_on, "none");
  // Latency averaged over the samples' own exits: Lat(l) = 10 + 11 l.
  EXPECT_DOUBLE_EQ(r.expected_latency_ms, (32.0 + 54.0 + 21.0) / 3);
  EXPECT_DOUBLE_EQ(r.full_latency_ms, 54.0);

  o.tau = 0.5;  // everything is confident at layer 1
  const SelectionResult eager = select_exit(p, "pedestrian", o);
  EXPECT_EQ(eager.exit_layer, 1);
  EXPECT_DOUBLE_EQ(eager.test_accuracy, 0.0);
}

TEST(SelectExit, ConfidenceNeedsProbabilities) {
  Profile p;
  p.n_layers = 2;
  p.tasks = {{"animal", {"yes", "no"}, "generate"}};
  p.shards = {{0, 1}};
  p.samples = {{0, "a", "animal", Split::Test, 0, {0, 0}, {}}};
  p.records_total = 1;
  SelectionOptions o;
  o.policy = SelectionPolicy::Confidence;
  const std::string e = error_of([&] { select_exit(p, "animal", o); });
  EXPECT_NE(e.find("task 'animal' has no label probabilities"), std::string::npos) << e;
  o.policy = SelectionPolicy::Paper;  // the count-based policies work without them
  EXPECT_EQ(select_exit(p, "animal", o).exit_layer, 2);
}

TEST(SelectExit, NoSamplesMeansFullDepth) {
  Profile p;
  p.n_layers = 6;
  p.tasks = {{"cyclist", {"yes", "no"}, "first-token"}};
  for (const SelectionPolicy policy : {SelectionPolicy::Paper, SelectionPolicy::Tolerance, SelectionPolicy::Risk,
                                       SelectionPolicy::Confidence}) {
    SelectionOptions o;
    o.policy = policy;
    const SelectionResult r = select_exit(p, "cyclist", o);
    EXPECT_EQ(r.exit_layer, 6) << selection_policy_name(policy);
    EXPECT_EQ(r.expected_latency_ms, 0.0);  // no latency measured
  }
}

TEST(SelectExit, BadOptionsAndUnknownTask) {
  const Profile p = example_profile();
  SelectionOptions o;
  o.delta = 0;
  EXPECT_NE(error_of([&] { select_exit(p, "vehicle", o); }).find("delta = 0"), std::string::npos);
  o = {};
  o.tau = 2;
  EXPECT_NE(error_of([&] { select_exit(p, "vehicle", o); }).find("tau = 2"), std::string::npos);
  EXPECT_NE(error_of([&] { select_exit(p, "boat", {}); }).find("no task 'boat' (known: vehicle)"), std::string::npos);
}

TEST(SelectExit, PolicyNames) {
  for (const SelectionPolicy policy : {SelectionPolicy::Paper, SelectionPolicy::Tolerance, SelectionPolicy::Risk,
                                       SelectionPolicy::Fraction, SelectionPolicy::Confidence})
    EXPECT_EQ(selection_policy_from_name(selection_policy_name(policy)), policy);
  EXPECT_EQ(selection_policy_name(SelectionPolicy::Risk), "risk");
  EXPECT_FALSE(selection_policy_from_name("greedy").has_value());
}

// ---- Lat(l) ----

TEST(ExpectedLatency, InterpolatesAndExtrapolates) {
  Profile p;
  p.n_layers = 16;
  p.latency = {{4, 10, 40, 4}, {8, 10, 80, 8}};
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 6, 1), 10 + 60 + 6);
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 8, 3), 10 + 80 + 24);
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 2, 1), 10 + 20 + 2);      // below the measurements
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 16, 1), 10 + 160 + 16);   // above
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 6.5, 0), 10 + 65);
  p.latency = {{8, 10, 80, 8}, {4, 10, 40, 4}};  // order does not matter
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 6, 1), 76);
  p.latency = {{8, 10, 80, 8}};  // one measurement: the decoder part scales with depth
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 4, 1), 10 + 0.5 * 88);
  p.latency.clear();
  EXPECT_EQ(expected_latency_ms(p, 4, 1), 0.0);
  EXPECT_NE(error_of([&] { expected_latency_ms(p, 4, -1); }).find("n_answer_tokens"), std::string::npos);
}

TEST(ExpectedLatency, NeverNegativeFarBelowTheMeasurements) {
  Profile p;
  p.latency = {{10, 5, 100, 10}, {20, 5, 300, 30}};  // both lines cross zero at l = 5
  EXPECT_DOUBLE_EQ(expected_latency_ms(p, 2, 1), 5.0);
}

}  // namespace
}  // namespace navee
