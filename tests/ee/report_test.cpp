// The Nav-EE report on a hand-built profile: two tasks, L = 8, deterministic synthetic samples whose
// accuracy rises with depth, and a synthetic Lat(l).

#include <navee/core/error.hpp>
#include <navee/ee/report.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace navee {
namespace {

constexpr int kLayers = 8;
const std::string kOddTask = "light <&> state";  // must come out escaped everywhere

// A sample becomes right from its "onset" layer on (before it, its guess cycles through the labels:
// about chance); every seventh is never right and every eleventh "overthinks" (right in the middle, wrong
// at full depth), so the full model is not perfect and shallower exits can match it. The predicted
// label's probability grows with depth when it is right and stays low when it is wrong.
SampleResult make_sample(int64_t index, const std::string& task, int n_labels, int max_onset, bool with_probs) {
  SampleResult s;
  s.index = index;
  s.id = task + "/" + std::to_string(index);
  s.task = task;
  const int64_t k = index % 5;
  s.split = k < 3 ? Split::Train : k == 3 ? Split::Calibration : Split::Test;
  s.label = static_cast<int>(index % n_labels);
  uint64_t h = static_cast<uint64_t>(index) * 0x9E3779B97F4A7C15ull;  // onset independent of split and label
  h ^= h >> 29;
  const int onset = 1 + static_cast<int>(h % static_cast<uint64_t>(max_onset));
  const bool never = index % 7 == 3;
  const bool overthinks = index % 11 == 5;
  for (int l = 1; l <= kLayers; ++l) {
    const bool right = !never && l >= onset && !(overthinks && l == kLayers);
    int predicted = static_cast<int>((index + l) % n_labels);
    if (right) predicted = s.label;
    else if (predicted == s.label) predicted = (s.label + 1) % n_labels;
    s.predicted.push_back(predicted);
    if (!with_probs) continue;
    const float top = right ? std::min(0.95f, 0.5f + 0.06f * static_cast<float>(l)) : 0.55f;
    for (int j = 0; j < n_labels; ++j)
      s.label_probs.push_back(j == predicted ? top : (1.0f - top) / static_cast<float>(n_labels - 1));
  }
  return s;
}

Profile make_profile(bool with_latency) {
  Profile p;
  p.model = {"models/tiny-llava.gguf", "0123456789abcdef0123", "models/mmproj.gguf", "fedcba9876543210", "llama",
             "tiny llava", kLayers};
  p.manifest_path = "data/manifest.jsonl";
  p.manifest_sha256 = "aaaabbbbccccdddd";
  p.prompt_template = "vicuna";
  p.n_layers = kLayers;
  p.tasks = {{"pedestrian", {"yes", "no"}, "first-token"}, {kOddTask, {"red", "yellow", "green", "off"}, "generate"}};
  for (int64_t i = 0; i < 80; ++i) {
    const bool first = i % 2 == 0;
    p.samples.push_back(first ? make_sample(i, "pedestrian", 2, 7, true) : make_sample(i, kOddTask, 4, 5, false));
  }
  if (with_latency)
    for (int l = 1; l <= kLayers; ++l) p.latency.push_back({l, 50.0, 10.0 * l, 2.0 * l});
  p.shards = {{0, 1}};
  p.records_total = 80;
  return p;
}

SelectionResult make_result(const std::string& task, SelectionPolicy policy, int exit, double test_acc,
                            bool with_latency) {
  SelectionResult r;
  r.task = task;
  r.policy = policy;
  r.exit_layer = exit;
  r.mean_exit_layer = policy == SelectionPolicy::Confidence ? exit - 0.5 : exit;
  r.selected_on = "train";
  r.n_select = 24;
  r.n_test = 8;
  r.select_accuracy = 0.875;
  r.test_accuracy = test_acc;
  r.full_select_accuracy = 0.9;
  r.full_test_accuracy = 0.875;
  if (with_latency) {
    r.expected_latency_ms = 50 + 12.0 * exit;
    r.full_latency_ms = 50 + 12.0 * kLayers;
  }
  r.detail = "first layer at full accuracy <train>";
  return r;
}

// The comparison a real run would produce, spelled out by hand so that rendering is tested on its own.
ReportInput make_input(const Profile& p, bool with_latency) {
  ReportInput in;
  in.profile = &p;
  in.generated_by = "navee report --profile p.json --policy paper";
  for (const auto& t : p.tasks) {
    TaskComparison c;
    c.task = t.id;
    c.navee = make_result(t.id, SelectionPolicy::Paper, 5, 0.875, with_latency);
    c.fraction = make_result(t.id, SelectionPolicy::Fraction, 4, 0.75, with_latency);
    if (t.scoring == "generate") {
      c.confidence.task = t.id;
      c.confidence.policy = SelectionPolicy::Confidence;
      c.confidence.detail = "skipped: generate-mode scoring records no label probabilities";
    } else {
      c.confidence = make_result(t.id, SelectionPolicy::Confidence, 7, 0.8, with_latency);
    }
    in.tasks.push_back(std::move(c));
  }
  in.options = SelectionOptions{};
  return in;
}

// A small structural check, enough to catch what would break a browser's rendering: every non-void
// element closed in order, no stray '<' or unescaped '&' in text or attributes. Returns "" when fine.
std::string check_well_formed(const std::string& html) {
  static const std::vector<std::string> kVoid = {"meta", "br", "hr", "img", "input", "link"};
  std::vector<std::string> open;
  size_t i = 0;
  while (i < html.size()) {
    const char c = html[i];
    if (c == '&') {
      size_t j = i + 1;
      if (j < html.size() && html[j] == '#') ++j;
      while (j < html.size() && std::isalnum(static_cast<unsigned char>(html[j]))) ++j;
      if (j == i + 1 || j >= html.size() || html[j] != ';') return "unescaped '&' at offset " + std::to_string(i);
      i = j + 1;
      continue;
    }
    if (c != '<') {
      ++i;
      continue;
    }
    if (html.compare(i, 4, "<!--") == 0) {
      const size_t end = html.find("-->", i);
      if (end == std::string::npos) return "unterminated comment";
      i = end + 3;
      continue;
    }
    if (html.compare(i, 2, "<!") == 0) {
      i = html.find('>', i) + 1;
      continue;
    }
    const bool closing = i + 1 < html.size() && html[i + 1] == '/';
    size_t j = i + (closing ? 2 : 1);
    const size_t name_start = j;
    while (j < html.size() && (std::isalnum(static_cast<unsigned char>(html[j])) || html[j] == '-' || html[j] == ':')) ++j;
    const std::string name = html.substr(name_start, j - name_start);
    if (name.empty()) return "stray '<' at offset " + std::to_string(i);
    // Find the tag's end outside quoted attribute values.
    char quote = 0;
    while (j < html.size() && (quote != 0 || html[j] != '>')) {
      if (quote == 0 && (html[j] == '"' || html[j] == '\'')) quote = html[j];
      else if (quote != 0 && html[j] == quote) quote = 0;
      else if (quote != 0 && html[j] == '<') return "'<' inside an attribute of <" + name + ">";
      ++j;
    }
    if (j >= html.size()) return "unterminated tag <" + name + ">";
    const bool self_closing = html[j - 1] == '/';
    i = j + 1;
    if (closing) {
      if (open.empty() || open.back() != name)
        return "</" + name + "> closes " + (open.empty() ? std::string("nothing") : "<" + open.back() + ">");
      open.pop_back();
    } else if (!self_closing && std::find(kVoid.begin(), kVoid.end(), name) == kVoid.end()) {
      open.push_back(name);
      if (name == "style") {  // raw text up to its end tag
        const size_t end = html.find("</style>", i);
        if (end == std::string::npos) return "unterminated <style>";
        i = end;
      }
    }
  }
  if (!open.empty()) return "<" + open.back() + "> never closed";
  return "";
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// The accuracy charts, in order, as separate strings.
std::vector<std::string> svgs(const std::string& html) {
  std::vector<std::string> out;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1))
    out.push_back(html.substr(at, html.find("</svg>", at) - at));
  return out;
}

TEST(Report, CheckerCatchesBrokenMarkup) {
  // The checker itself must be able to fail, or the tests below prove nothing.
  EXPECT_EQ(check_well_formed("<table><tr><td>a</td></tr></table>"), "");
  EXPECT_NE(check_well_formed("<table><tr><td>a</tr></table>"), "");
  EXPECT_NE(check_well_formed("<section><svg></section>"), "");
  EXPECT_NE(check_well_formed("<td>light <&> state</td>"), "");
  EXPECT_NE(check_well_formed("<section>"), "");
}

TEST(Report, HtmlIsWellFormedAndSelfContained) {
  const Profile p = make_profile(true);
  const std::string html = render_report_html(make_input(p, true));
  EXPECT_EQ(check_well_formed(html), "");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(count(html, "<section"), 6u);
  EXPECT_EQ(count(html, "<section"), count(html, "</section>"));
  EXPECT_EQ(count(html, "<table"), count(html, "</table>"));
  EXPECT_EQ(count(html, "<svg"), count(html, "</svg>"));
  EXPECT_EQ(html.find("<script"), std::string::npos);
  for (const char* external : {"src=", "href=", "url(", "@import", "<link", "<img"})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  // The only address allowed is the SVG namespace name, which nothing fetches.
  std::string without_ns = html;
  const std::string ns = "xmlns=\"http://www.w3.org/2000/svg\"";
  for (size_t at = without_ns.find(ns); at != std::string::npos; at = without_ns.find(ns)) without_ns.erase(at, ns.size());
  EXPECT_EQ(without_ns.find("http"), std::string::npos);
}

TEST(Report, EveryTaskHasItsChartWithDashedFullDepthLineAndExitMarker) {
  const Profile p = make_profile(true);
  const std::string html = render_report_html(make_input(p, true));
  const auto charts = svgs(html);
  ASSERT_EQ(charts.size(), 3u);  // two tasks and the latency chart
  const std::vector<std::string> titles = {"pedestrian: accuracy against exit layer",
                                           "light &lt;&amp;&gt; state: accuracy against exit layer"};
  for (size_t k = 0; k < titles.size(); ++k) {
    SCOPED_TRACE(titles[k]);
    EXPECT_NE(charts[k].find(titles[k]), std::string::npos);
    EXPECT_NE(charts[k].find("full depth, train"), std::string::npos);
    // The full-depth polyline: dashed, two points at l = 1 and l = L.
    EXPECT_NE(charts[k].find("stroke-dasharray=\"6 4\" points="), std::string::npos);
    EXPECT_NE(charts[k].find("Nav-EE (paper): 5"), std::string::npos);
    EXPECT_NE(charts[k].find("General-EE: 4"), std::string::npos);
    EXPECT_NE(charts[k].find("train (n = 24)"), std::string::npos);
    EXPECT_NE(charts[k].find("test (n = 8)"), std::string::npos);
  }
  // Only the task with label probabilities shows the confidence curve.
  EXPECT_NE(charts[0].find("mean true-label prob."), std::string::npos);
  EXPECT_EQ(charts[1].find("mean true-label prob."), std::string::npos);
  EXPECT_NE(charts[2].find("Latency against exit layer"), std::string::npos);
  EXPECT_NE(charts[2].find("decode / token"), std::string::npos);
}

TEST(Report, EscapesTaskIdsAndDetails) {
  const Profile p = make_profile(true);
  const std::string html = render_report_html(make_input(p, true));
  EXPECT_EQ(html.find(kOddTask), std::string::npos);
  EXPECT_EQ(html.find("<train>"), std::string::npos);
  EXPECT_GE(count(html, "light &lt;&amp;&gt; state"), 5u);  // samples table, chart, selected, comparison, notes
  EXPECT_NE(html.find("&lt;train&gt;"), std::string::npos);
}

TEST(Report, TablesShowSelectionsComparisonAndIdentity) {
  const Profile p = make_profile(true);
  const std::string html = render_report_html(make_input(p, true));
  for (const char* expected :
       {"models/tiny-llava.gguf", "sha256 0123456789ab", "fedcba987654", "data/manifest.jsonl", "vicuna",
        "navee report --profile p.json --policy paper",  // generated_by
        "5 / 8", "62.5%",                                // exit and share of L
        "87.5%", "110.0 ms", "146.0 ms", "24.7%",        // accuracy, latency Nav-EE / full, saving
        "General-EE (fraction)", "98.0 ms", "32.9%", "-12.5 pp", "6.5 (mean)",
        "skipped: generate-mode scoring records no label probabilities",
        "Acc_train(l) &gt;= Acc_train(L)", "ceil(0.5 L)", "tau = 0.9"})
    EXPECT_NE(html.find(expected), std::string::npos) << expected;
  // Samples per task and split: 40 each, 24 train / 8 calibration / 8 test.
  EXPECT_NE(html.find("<td class=\"num\">24</td><td class=\"num\">8</td><td class=\"num\">8</td><td "
                      "class=\"num\">40</td>"),
            std::string::npos);
}

TEST(Report, WithoutLatencySaysSoInsteadOfPlotting) {
  const Profile p = make_profile(false);
  const std::string html = render_report_html(make_input(p, false));
  EXPECT_EQ(check_well_formed(html), "");
  EXPECT_EQ(svgs(html).size(), 2u);
  EXPECT_NE(html.find("no latency measurements"), std::string::npos);
  EXPECT_EQ(html.find(" ms<"), std::string::npos);  // no millisecond figure anywhere
}

TEST(Report, SummaryListsEveryTask) {
  const Profile p = make_profile(true);
  const std::string text = render_report_summary(make_input(p, true));
  EXPECT_NE(text.find("pedestrian"), std::string::npos);
  EXPECT_NE(text.find(kOddTask), std::string::npos);  // plain text: not escaped
  EXPECT_EQ(count(text, "5/8"), 2u);
  EXPECT_EQ(count(text, "87.5% -> 87.5%"), 2u);
  EXPECT_EQ(count(text, "146.0 ms -> 110.0 ms"), 2u);
  EXPECT_EQ(count(text, "24.7%"), 2u);
  // Rows are aligned: every table line (header, rule, tasks) starts its second column at the same place.
  EXPECT_NE(text.find("task             policy"), std::string::npos) << text;
}

TEST(Report, LatencyChartNamesEveryTaskAtASharedExit) {
  const Profile p = make_profile(true);
  ReportInput in = make_input(p, true);  // both tasks exit at 5
  const auto charts = svgs(render_report_html(in));
  ASSERT_EQ(charts.size(), 3u);
  EXPECT_NE(charts[2].find("5: pedestrian, light &lt;&amp;&gt; state"), std::string::npos);
  in.tasks[1].navee.exit_layer = 3;
  const auto moved = svgs(render_report_html(in));
  EXPECT_NE(moved[2].find("5: pedestrian<"), std::string::npos);
  EXPECT_NE(moved[2].find("3: light &lt;&amp;&gt; state<"), std::string::npos);
}

TEST(Report, EmptyProfileStillRenders) {
  Profile p;  // no tasks, no samples, L = 0: a report of nothing, not a crash
  ReportInput in;
  in.profile = &p;
  const std::string html = render_report_html(in);
  EXPECT_EQ(check_well_formed(html), "");
  EXPECT_NE(html.find("No tasks were selected"), std::string::npos);
  EXPECT_NE(render_report_summary(in).find("(no tasks)"), std::string::npos);
}

TEST(Report, NoProfileIsAnError) {
  ReportInput in;
  EXPECT_THROW(render_report_html(in), Error);
  EXPECT_THROW(render_report_summary(in), Error);
}

TEST(Report, ComparePoliciesRunsEveryPolicyAndSkipsConfidenceForGenerate) {
  const Profile p = make_profile(true);
  SelectionOptions o;
  o.policy = SelectionPolicy::Paper;
  o.fraction = 0.5;
  o.tau = 0.6;
  const auto cmp = compare_policies(p, o);
  ASSERT_EQ(cmp.size(), 2u);
  EXPECT_EQ(cmp[0].task, "pedestrian");
  EXPECT_EQ(cmp[1].task, kOddTask);
  for (const auto& c : cmp) {
    SCOPED_TRACE(c.task);
    const SelectionResult direct = select_exit(p, c.task, o);
    EXPECT_EQ(c.navee.exit_layer, direct.exit_layer);
    EXPECT_EQ(c.navee.policy, SelectionPolicy::Paper);
    EXPECT_EQ(c.fraction.policy, SelectionPolicy::Fraction);
    EXPECT_EQ(c.fraction.exit_layer, 4);  // ceil(0.5 * 8)
  }
  EXPECT_FALSE(confidence_skipped(cmp[0]));
  EXPECT_EQ(cmp[0].confidence.policy, SelectionPolicy::Confidence);
  EXPECT_GE(cmp[0].confidence.exit_layer, 1);
  EXPECT_TRUE(confidence_skipped(cmp[1]));
  EXPECT_NE(cmp[1].confidence.detail.find("generate"), std::string::npos);
}

TEST(Report, ComparePoliciesSkipsConfidenceForATaskWithoutSamples) {
  Profile p = make_profile(true);
  p.tasks.push_back({"animal", {"yes", "no"}, "first-token"});
  const auto cmp = compare_policies(p, SelectionOptions{});
  ASSERT_EQ(cmp.size(), 3u);
  EXPECT_TRUE(confidence_skipped(cmp[2]));
  EXPECT_NE(cmp[2].confidence.detail.find("no samples"), std::string::npos);
  ReportInput in;
  in.profile = &p;
  in.tasks = cmp;
  const std::string html = render_report_html(in);
  EXPECT_EQ(check_well_formed(html), "");
  EXPECT_EQ(html.find("animal: accuracy against exit layer"), std::string::npos);  // an empty plot says nothing
  EXPECT_NE(html.find("animal: no samples were profiled"), std::string::npos);
  EXPECT_EQ(svgs(html).size(), 3u);
}

// Leaves the rendered report of the real pipeline (compare_policies -> render) in the temp folder, for a
// look in a browser (scripts/screenshot-report).
TEST(Report, WritesInspectableReport) {
  const Profile p = make_profile(true);
  ReportInput in;
  in.profile = &p;
  in.generated_by = "report_test";
  in.options = SelectionOptions{};
  in.options->tau = 0.6;
  in.tasks = compare_policies(p, *in.options);
  const std::string html = render_report_html(in);
  EXPECT_EQ(check_well_formed(html), "");

  const auto dir = std::filesystem::temp_directory_path() / "navee-report-test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "report.html";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << html;
    ASSERT_TRUE(out.good()) << path;
  }
  std::ifstream back(path, std::ios::binary);
  const std::string read((std::istreambuf_iterator<char>(back)), std::istreambuf_iterator<char>());
  EXPECT_EQ(read, html);
  std::cout << "report written to " << path.string() << "\n" << render_report_summary(in);
}

}  // namespace
}  // namespace navee
