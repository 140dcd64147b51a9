// What `navee drive` ends with: percentiles, the per-context summary on a hand-made drive whose numbers
// are worked out below, the terminal table, and report.html (sections, escaping, frames on the map of the
// shipped Autoware sample drive).

#include <navee/nav/lookahead.hpp>
#include <navee/nav/map_svg.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/drive_report.hpp>

#include <gtest/gtest.h>

#include <filesystem>

#include "support/error_text.hpp"

namespace {

using namespace navee::runtime;
using navee::test::error_of;

TaskResult task(const std::string& id, int exit, const std::string& label, const std::string& fallback = "") {
  TaskResult t;
  t.task = id;
  t.planned_exit = exit;
  t.exit_layer = exit;
  t.label = label;
  t.confidence = 0.9;
  t.probs = {{label, 0.9}};
  t.fallback = fallback;
  return t;
}

FrameResult frame(double t, const std::string& context, double total_ms, std::optional<double> full_ms,
                  std::vector<TaskResult> tasks, std::map<std::string, std::string> full_labels = {}) {
  FrameResult f;
  f.t_s = t;
  f.context = context;
  f.latency.total_ms = total_ms;
  f.full_depth_total_ms = full_ms;
  f.tasks = std::move(tasks);
  f.full_depth_labels = std::move(full_labels);
  return f;
}

constexpr const char* kLight = "traffic_light_state";
constexpr const char* kPed = "pedestrian";

// traffic_light_zone: processed totals 10 20 30 40 50 (one more frame dropped, at 999 ms so that counting it
// would show), full depth 40 40 50 on three of them; crosswalk: 15 25, full depth 30 on the first.
std::vector<FrameResult> drive() {
  std::vector<FrameResult> f;
  f.push_back(frame(0.0, "traffic_light_zone", 10, 40, {task(kLight, 3, "red"), task(kPed, 5, "no")},
                    {{kLight, "red"}, {kPed, "yes"}}));
  f.push_back(frame(0.1, "traffic_light_zone", 20, 40,
                    {task(kLight, 3, "red"), task(kLight, 5, "green", "low_confidence"), task(kPed, 5, "no")},
                    {{kLight, "red"}, {std::string(kLight) + "#1", "red"}, {kPed, "no"}}));
  FrameResult dropped = frame(0.2, "traffic_light_zone", 999, 999, {});
  dropped.dropped = true;
  dropped.drop_reason = "replaced by frame 3";
  f.push_back(dropped);
  FrameResult late = frame(0.3, "traffic_light_zone", 30, std::nullopt, {task(kLight, 3, "red", "stale_pose+no_roi")});
  late.late = true;
  f.push_back(late);
  f.push_back(frame(0.4, "traffic_light_zone", 40, 50, {task(kLight, 3, "red")}));
  f.push_back(frame(0.5, "crosswalk", 15, 30, {task(kPed, 4, "yes", "low_confidence")}, {{kPed, "yes"}}));
  TaskResult escalated = task(kPed, 6, "yes");
  escalated.planned_exit = 4;
  escalated.escalation_path = {4, 6};
  f.push_back(frame(0.6, "crosswalk", 25, std::nullopt, {escalated}));
  f.push_back(frame(0.7, "traffic_light_zone", 50, std::nullopt, {task(kLight, 3, "red")}));
  return f;
}

TEST(DriveSummary, PercentileByNearestRank) {
  EXPECT_EQ(percentile({}, 50), 0.0);
  const std::vector<double> v{7, 3, 10, 1, 2, 9, 4, 6, 5, 8};  // 1..10, unsorted
  EXPECT_EQ(percentile(v, 0), 1);
  EXPECT_EQ(percentile(v, 10), 1);
  EXPECT_EQ(percentile(v, 11), 2);
  EXPECT_EQ(percentile(v, 50), 5);
  EXPECT_EQ(percentile(v, 90), 9);
  EXPECT_EQ(percentile(v, 95), 10);
  EXPECT_EQ(percentile(v, 100), 10);
  EXPECT_EQ(percentile({42}, 95), 42);
  // p * n / 100 a whole number in exact arithmetic, not in binary: 95% of 20 is rank 19.
  std::vector<double> twenty;
  for (int i = 1; i <= 20; ++i) twenty.push_back(i);
  EXPECT_EQ(percentile(twenty, 95), 19);
  EXPECT_NE(error_of([] { percentile({1}, 101); }).find("outside [0, 100]"), std::string::npos);
  EXPECT_NE(error_of([] { percentile({1}, -1); }).find("outside [0, 100]"), std::string::npos);
}

TEST(DriveSummary, PerContextNumbers) {
  const auto frames = drive();
  const DriveSummary s = summarize_drive(frames, 16);
  EXPECT_EQ(s.n_layers, 16);
  ASSERT_EQ(s.contexts.size(), 2U);
  const ContextSummary& a = s.contexts[0];
  EXPECT_EQ(a.context, "traffic_light_zone") << "in order of first appearance";
  EXPECT_EQ(a.frames, 5);
  EXPECT_EQ(a.dropped, 1);
  EXPECT_EQ(a.late, 1);
  EXPECT_EQ(a.p50_ms, 30);
  EXPECT_EQ(a.p95_ms, 50);
  EXPECT_EQ(a.max_ms, 50) << "the dropped frame's 999 ms is not a latency";
  EXPECT_EQ(a.full_p50_ms, 40);
  EXPECT_EQ(a.full_p95_ms, 50);
  EXPECT_EQ(a.full_max_ms, 50);
  ASSERT_TRUE(a.saving.has_value());
  EXPECT_DOUBLE_EQ(*a.saving, 1.0 - 70.0 / 130.0);  // frames with a full-depth pass only
  ASSERT_TRUE(a.agreement.has_value());
  // Frame 0: light agrees, pedestrian not; frame 1: light, light#1 (green vs red: not), pedestrian.
  EXPECT_DOUBLE_EQ(*a.agreement, 3.0 / 5.0);
  EXPECT_EQ(a.fallbacks, (std::map<std::string, int64_t>{{"low_confidence", 1}, {"no_roi", 1}, {"stale_pose", 1}}));
  EXPECT_EQ(a.exits, (std::map<std::string, int>{{kLight, 3}, {kPed, 5}}));

  const ContextSummary& b = s.contexts[1];
  EXPECT_EQ(b.context, "crosswalk");
  EXPECT_EQ(b.frames, 2);
  EXPECT_EQ(b.dropped, 0);
  EXPECT_EQ(b.p50_ms, 15);
  EXPECT_EQ(b.p95_ms, 25);
  EXPECT_EQ(b.max_ms, 25);
  EXPECT_EQ(b.full_p50_ms, 30);
  EXPECT_DOUBLE_EQ(b.saving.value(), 0.5);
  EXPECT_DOUBLE_EQ(b.agreement.value(), 1.0);
  EXPECT_EQ(b.exits.at(kPed), 4) << "a tie (4 once, 6 once) goes to the shallower exit";

  const ContextSummary& all = s.overall;
  EXPECT_EQ(all.context, "all");
  EXPECT_EQ(all.frames, 7);
  EXPECT_EQ(all.dropped, 1);
  EXPECT_EQ(all.late, 1);
  EXPECT_EQ(all.p50_ms, 25);  // 10 15 20 25 30 40 50
  EXPECT_EQ(all.p95_ms, 50);
  EXPECT_EQ(all.max_ms, 50);
  EXPECT_EQ(all.full_p50_ms, 40);  // 30 40 40 50
  EXPECT_EQ(all.full_p95_ms, 50);
  EXPECT_DOUBLE_EQ(all.saving.value(), 1.0 - 85.0 / 160.0);
  EXPECT_DOUBLE_EQ(all.agreement.value(), 4.0 / 6.0);
  EXPECT_EQ(all.fallbacks, (std::map<std::string, int64_t>{{"low_confidence", 2}, {"no_roi", 1}, {"stale_pose", 1}}));
  EXPECT_EQ(all.exits, (std::map<std::string, int>{{kLight, 3}, {kPed, 5}}));
}

TEST(DriveSummary, SkippedTasksCountAsFallbacksOnly) {
  // The no_roi fallback's skip: exit 0, no label. It is neither an answer nor an exit used.
  FrameResult f;
  f.context = "crosswalk";
  f.latency.total_ms = 10;
  f.full_depth_total_ms = 20;
  TaskResult ran;
  ran.task = "waymo_person";
  ran.exit_layer = 5;
  ran.label = "yes";
  TaskResult skipped;
  skipped.task = "pedestrian";
  skipped.planned_exit = 3;
  skipped.fallback = "no_roi";
  f.tasks = {ran, skipped};
  f.full_depth_labels = {{"waymo_person", "no"}, {"pedestrian", ""}};
  const std::vector<FrameResult> frames{f};
  const DriveSummary s = summarize_drive(frames, 8);
  ASSERT_EQ(s.contexts.size(), 1U);
  EXPECT_EQ(s.contexts[0].exits, (std::map<std::string, int>{{"waymo_person", 5}}));
  ASSERT_TRUE(s.contexts[0].agreement.has_value());
  EXPECT_DOUBLE_EQ(*s.contexts[0].agreement, 0.0);  // one answer, and it differs; the skip is not one
  EXPECT_EQ(s.contexts[0].fallbacks.at("no_roi"), 1);
}

TEST(DriveSummary, NothingMeasuredStaysUnset) {
  const DriveSummary empty = summarize_drive({}, 8);
  EXPECT_TRUE(empty.contexts.empty());
  EXPECT_EQ(empty.overall.frames, 0);
  EXPECT_EQ(empty.overall.p50_ms, 0);
  EXPECT_FALSE(empty.overall.saving.has_value());
  EXPECT_FALSE(empty.overall.agreement.has_value());
  EXPECT_FALSE(empty.overall.full_p50_ms.has_value());
  const std::string text = drive_summary_text(empty);
  EXPECT_NE(text.find("fallbacks: none"), std::string::npos) << text;
  EXPECT_NE(text.find("agreement with full depth: not measured"), std::string::npos) << text;
}

TEST(DriveSummary, TextTable) {
  const auto frames = drive();
  const std::string text = drive_summary_text(summarize_drive(frames, 16));
  std::vector<std::string> lines;
  for (size_t pos = 0, end = 0; pos < text.size(); pos = end + 1) {
    end = text.find('\n', pos);
    lines.push_back(text.substr(pos, end - pos));
  }
  ASSERT_GE(lines.size(), 4U) << text;
  EXPECT_EQ(lines[0].rfind("context", 0), 0U) << text;
  for (const char* column : {"frames", "dropped", "late", "p50 ms", "p95 ms", "max ms", "full p50 ms", "saving", "exits"}) {
    EXPECT_NE(lines[0].find(column), std::string::npos) << column;
  }
  EXPECT_EQ(lines[1].rfind("traffic_light_zone", 0), 0U) << text;
  EXPECT_EQ(lines[2].rfind("crosswalk", 0), 0U) << text;
  EXPECT_EQ(lines[3].rfind("all", 0), 0U) << text;
  // Columns line up: every row's numbers end where the header's names end.
  EXPECT_EQ(lines[1].find("30.0") + 4, lines[0].find("p50 ms") + 6) << text;
  EXPECT_EQ(lines[3].find("25.0") + 4, lines[0].find("p50 ms") + 6) << text;
  EXPECT_NE(lines[1].find("46.2%"), std::string::npos) << text;
  EXPECT_NE(lines[1].find("pedestrian@5 traffic_light_state@3"), std::string::npos) << text;
  EXPECT_NE(lines[2].find("pedestrian@4"), std::string::npos) << text;
  EXPECT_NE(text.find("fallback low_confidence: 2 task runs (traffic_light_zone 1, crosswalk 1)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("fallback stale_pose: 1 task run (traffic_light_zone 1)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("agreement with full depth: 66.7% of answers (traffic_light_zone 60.0%, crosswalk 100.0%)"),
            std::string::npos)
      << text;
}

size_t count(const std::string& haystack, const std::string& needle) {
  size_t n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

TEST(DriveReportHtml, SectionsChartsAndEscaping) {
  auto frames = drive();
  frames[5].context = "cross<walk>";
  frames[6].context = "cross<walk>";
  frames[5].tasks[0].task = "ped&<x>";
  DriveReportInput in;
  in.frames = frames;
  in.n_layers = 16;
  in.title = "drive <1>";
  in.sources = {{"frames", "/d/frames.csv"}, {"model", "m<odel>.gguf"}};
  const std::string html = drive_report_html(in);

  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0U);
  for (const char* id : {"summary", "contexts", "exits", "latency", "map", "frames"}) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\">"), std::string::npos) << id;
  }
  EXPECT_NE(html.find("<h1>drive &lt;1&gt;</h1>"), std::string::npos);
  EXPECT_NE(html.find("<code>m&lt;odel&gt;.gguf</code>"), std::string::npos);
  EXPECT_NE(html.find("cross&lt;walk&gt;"), std::string::npos);
  EXPECT_NE(html.find("ped&amp;&lt;x&gt;"), std::string::npos);
  EXPECT_EQ(html.find("cross<walk>"), std::string::npos) << "a context name is text, never markup";
  EXPECT_EQ(html.find("ped&<x>"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos) << "self-contained: nothing linked";
  EXPECT_EQ(html.find(" src="), std::string::npos);

  // Chart 1: a band per run of one context (zone, crosswalk, zone again), a tick per processed frame,
  // a triangle per frame with a fallback, a cross for the drop and a diamond for the late frame.
  const size_t bands = html.find("<g id=\"bands\">");
  ASSERT_NE(bands, std::string::npos);
  const std::string band_group = html.substr(bands, html.find("</g>", bands) - bands);
  EXPECT_EQ(count(band_group, "<rect data-context=\"traffic_light_zone\""), 2U);
  EXPECT_EQ(count(band_group, "<rect data-context=\"cross&lt;walk&gt;\""), 1U);
  const size_t ticks = html.find("<g id=\"frame_ticks\"");
  EXPECT_EQ(count(html.substr(ticks, html.find("</g>", ticks) - ticks), "<line"), 7U);
  const size_t fb = html.find("<g id=\"fallbacks\"");
  EXPECT_EQ(count(html.substr(fb, html.find("</g>", fb) - fb), "<polygon"), 3U);
  const size_t drops = html.find("<g id=\"drops\">");
  const std::string drop_group = html.substr(drops, html.find("</g>", drops) - drops);
  EXPECT_EQ(count(drop_group, "<path"), 1U);
  EXPECT_NE(drop_group.find("dropped: replaced by frame 3"), std::string::npos);
  EXPECT_EQ(count(drop_group, "<polygon"), 1U);
  // Chart 2: one chart per task, with full depth; chart 3: total and full depth.
  EXPECT_NE(html.find("exit layer: traffic_light_state"), std::string::npos);
  EXPECT_NE(html.find("exit layer: pedestrian"), std::string::npos);
  EXPECT_NE(html.find("exit layer: ped&amp;&lt;x&gt;"), std::string::npos);
  EXPECT_NE(html.find("full depth (L = 16)"), std::string::npos);
  EXPECT_NE(html.find("latency over time"), std::string::npos);
  // No map inputs: the section says so instead of drawing.
  EXPECT_NE(html.find("No map was given"), std::string::npos);
  // The frames table: one row per frame.
  const size_t table = html.find("<section id=\"frames\">");
  const std::string rows = html.substr(table);
  EXPECT_EQ(count(rows, "<tr"), 1U + frames.size());
  EXPECT_NE(rows.find("traffic_light_state@5 green (0.90)"), std::string::npos);
  EXPECT_NE(rows.find("traffic_light_state: stale_pose+no_roi"), std::string::npos);
  EXPECT_EQ(rows.find("The first"), std::string::npos);
}

TEST(DriveReportHtml, LongDrivesCapTheTable) {
  std::vector<FrameResult> frames;
  for (int i = 0; i < 600; ++i) frames.push_back(frame(0.1 * i, "open_road", 10, std::nullopt, {task(kPed, 4, "no")}));
  DriveReportInput in;
  in.frames = frames;
  in.n_layers = 8;
  const std::string html = drive_report_html(in);
  const std::string rows = html.substr(html.find("<section id=\"frames\">"));
  EXPECT_EQ(count(rows, "<tr"), 501U);
  EXPECT_NE(rows.find("The first 500 of 600 frames"), std::string::npos);
}

TEST(DriveReportHtml, FramesOnTheSampleMap) {
  namespace nav = navee::nav;
  const std::filesystem::path data = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "data";
  const nav::LaneletMap map = nav::load_file(data / "maps" / "autoware_sample_map.osm");
  const nav::RouteLookahead la(map, nav::load_route_json(data / "nav" / "autoware_sample_route.json").lanelets);
  const nav::SceneContextRules rules = nav::default_scene_context_rules();
  const nav::ReplayResult replay =
      replay_trajectory(la, nav::load_trajectory_csv(data / "nav" / "autoware_sample_drive.csv"), rules);
  ASSERT_GT(replay.samples.size(), 20U);

  // A frame at every fifth pose, every third with a fallback, and one without a pose (not drawn).
  std::vector<FrameResult> frames;
  size_t outlined = 0;
  for (size_t i = 0; i < replay.samples.size(); i += 5) {
    const nav::ReplaySample& s = replay.samples[i];
    const bool fb = frames.size() % 3 == 0;
    outlined += fb ? 1 : 0;
    FrameResult f = frame(s.pose.t_s, s.context, 12, 30, {task(kLight, 3, "red", fb ? "stale_route" : "")});
    f.x = s.pose.x;
    f.y = s.pose.y;
    frames.push_back(f);
  }
  frames.push_back(frame(replay.samples.back().pose.t_s + 0.1, "open_road", 12, 30, {task(kLight, 3, "red")}));

  DriveReportInput in;
  in.frames = frames;
  in.map = &map;
  in.lookahead = &la;
  in.replay = &replay;
  in.rules = &rules;
  in.n_layers = 16;
  in.title = "sample drive";
  const std::string html = drive_report_html(in);
  EXPECT_EQ(html.find("No map was given"), std::string::npos);
  const size_t map_at = html.find("<section id=\"map\">");
  ASSERT_NE(map_at, std::string::npos);
  const size_t markers = html.find("<g id=\"markers\">", map_at);
  ASSERT_NE(markers, std::string::npos) << "the frames are drawn on the map";
  const std::string group = html.substr(markers, html.find("</g>", markers) - markers);
  EXPECT_EQ(count(group, "<circle"), frames.size() - 1);
  EXPECT_EQ(count(group, "stroke=\"#e00000\""), outlined);
  EXPECT_NE(group.find("<title>t="), std::string::npos);
  // Each dot in its context's colour, the map's colours.
  EXPECT_NE(group.find("fill=\"" + nav::context_colour(rules, frames[0].context) + "\""), std::string::npos);
  // The bands use the same colours.
  EXPECT_NE(html.find("data-context=\"" + frames[0].context + "\" "), std::string::npos);

  // Without markers nav's picture has no marker group (its output is unchanged).
  EXPECT_EQ(nav::render_map_svg(map, la, replay, rules).find("id=\"markers\""), std::string::npos);
}

}  // namespace
