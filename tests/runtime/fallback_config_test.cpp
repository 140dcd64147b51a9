// The fallback configuration (fallbacks.hpp): the shipped config/fallbacks.yaml loads to the documented
// defaults, an empty document is every default, relative paths resolve against the file's folder, and
// every error names the source, the line and the key with what was expected.

#include <navee/runtime/fallbacks.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "support/error_text.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace navee::runtime;
using navee::test::error_of;
using ContextTasks = std::map<std::string, std::vector<std::string>>;

// The source tree: the build folder's parent when it is one (the usual build/ inside the checkout), else
// the folder above tests/ that holds this file (__FILE__ is absolute with Ninja).
fs::path source_dir() {
  const fs::path from_build = fs::path(NAVEE_BINARY_DIR).parent_path();
  if (fs::exists(from_build / "config" / "fallbacks.yaml")) return from_build;
  return fs::path(__FILE__).parent_path().parent_path().parent_path();
}

// What config/context_tasks.yaml holds (its content, written out: the test fails when either changes).
const ContextTasks kShippedContexts = {
    {"traffic_light_zone", {"traffic_light_state", "pedestrian", "vehicle"}},
    {"crosswalk", {"pedestrian", "cyclist"}},
    {"intersection", {"vehicle", "cyclist", "pedestrian"}},
    {"open_road", {"vehicle", "animal"}},
};

FallbackConfig parse_fallbacks(const std::string& yaml, const fs::path& base = "/cfg") {
  return parse_fallback_config(yaml, "fb.yaml", base);
}

std::string fallbacks_error(const std::string& yaml, const fs::path& base = "/cfg") {
  return error_of([&] { parse_fallbacks(yaml, base); });
}

using navee::test::write_text;

TEST(FallbackConfig, ShippedFileLoadsToTheDocumentedDefaults) {
  const fs::path file = source_dir() / "config" / "fallbacks.yaml";
  ASSERT_TRUE(fs::exists(file)) << file;
  const FallbackConfig c = load_fallback_config(file);
  EXPECT_EQ(c.source, file.string());
  EXPECT_DOUBLE_EQ(c.pose_max_age_s, 0.5);
  EXPECT_EQ(c.stale_pose.kind, StaleAction::Kind::FullDepth);
  EXPECT_TRUE(c.stale_pose.table.empty());
  EXPECT_DOUBLE_EQ(c.route_max_age_s, 0.0);
  EXPECT_EQ(c.stale_route.kind, StaleAction::Kind::FullDepth);
  EXPECT_TRUE(c.stale_route.table.empty());
  EXPECT_DOUBLE_EQ(c.confidence_tau, 0.0);
  EXPECT_EQ(c.escalation_step, 0);
  EXPECT_DOUBLE_EQ(c.deadline_ms, 0.0);
  EXPECT_EQ(c.queue_capacity, 1);
  EXPECT_FALSE(c.drop_if_started_late) << "start_late: run";
  EXPECT_FALSE(c.no_roi_skip) << "no_roi: full_depth";
  EXPECT_EQ(c.default_tasks, std::vector<std::string>{"vehicle"});
  // missing_context.contexts is context_tasks.yaml next to fallbacks.yaml, loaded.
  EXPECT_EQ(c.context_default_tasks, kShippedContexts);
  EXPECT_EQ(c.context_default_tasks, load_context_tasks(file.parent_path() / "context_tasks.yaml"));
}

TEST(FallbackConfig, ShippedContextTasksMatchTheirContent) {
  const ContextTasks m = load_context_tasks(source_dir() / "config" / "context_tasks.yaml");
  EXPECT_EQ(m, kShippedContexts);
  // The order inside each list is the file's order (the runtime runs tasks in that order).
  ASSERT_EQ(m.count("traffic_light_zone"), 1U);
  EXPECT_EQ(m.at("traffic_light_zone").front(), "traffic_light_state");
}

TEST(FallbackConfig, EmptyDocumentGivesEveryDefault) {
  for (const std::string text : {"", "# only a comment\n", "\n\n"}) {
    SCOPED_TRACE(text);
    const FallbackConfig c = parse_fallbacks(text);
    const FallbackConfig d;
    EXPECT_EQ(c.source, "fb.yaml");
    EXPECT_DOUBLE_EQ(c.pose_max_age_s, 0.5);
    EXPECT_DOUBLE_EQ(c.pose_max_age_s, d.pose_max_age_s);
    EXPECT_EQ(c.stale_pose.kind, StaleAction::Kind::FullDepth);
    EXPECT_DOUBLE_EQ(c.route_max_age_s, 0.0);
    EXPECT_EQ(c.stale_route.kind, StaleAction::Kind::FullDepth);
    EXPECT_TRUE(c.context_default_tasks.empty());
    EXPECT_TRUE(c.default_tasks.empty());
    EXPECT_DOUBLE_EQ(c.confidence_tau, 0.0);
    EXPECT_EQ(c.escalation_step, 0);
    EXPECT_DOUBLE_EQ(c.deadline_ms, 0.0);
    EXPECT_EQ(c.queue_capacity, 1);
    EXPECT_FALSE(c.drop_if_started_late);
    EXPECT_FALSE(c.no_roi_skip);
  }
}

TEST(FallbackConfig, EveryKeyIsRead) {
  const FallbackConfig c = parse_fallbacks(
      "stale_pose: {max_age_s: 0.25, action: table, table: cons-pose.yaml}\n"
      "stale_route: {max_age_s: 3, action: table, table: /abs/cons-route.yaml}\n"
      "missing_context: {tasks: [pedestrian, vehicle]}\n"
      "confidence: {tau: 0.6, step: 4}\n"
      "deadline: {deadline_ms: 120.5, queue_capacity: 3, start_late: drop}\n"
      "no_roi: skip\n");
  EXPECT_DOUBLE_EQ(c.pose_max_age_s, 0.25);
  EXPECT_EQ(c.stale_pose.kind, StaleAction::Kind::Table);
  EXPECT_EQ(c.stale_pose.table, fs::path("/cfg/cons-pose.yaml")) << "relative: against base_dir";
  EXPECT_DOUBLE_EQ(c.route_max_age_s, 3.0);
  EXPECT_EQ(c.stale_route.kind, StaleAction::Kind::Table);
  EXPECT_EQ(c.stale_route.table, fs::path("/abs/cons-route.yaml")) << "absolute: as given";
  EXPECT_EQ(c.default_tasks, (std::vector<std::string>{"pedestrian", "vehicle"}));
  EXPECT_TRUE(c.context_default_tasks.empty());
  EXPECT_DOUBLE_EQ(c.confidence_tau, 0.6);
  EXPECT_EQ(c.escalation_step, 4);
  EXPECT_DOUBLE_EQ(c.deadline_ms, 120.5);
  EXPECT_EQ(c.queue_capacity, 3);
  EXPECT_TRUE(c.drop_if_started_late);
  EXPECT_TRUE(c.no_roi_skip);
}

TEST(FallbackConfig, ExplicitDefaultsAreAccepted) {
  const FallbackConfig c = parse_fallbacks(
      "stale_pose: {action: full_depth}\n"
      "confidence: {tau: 1, step: 0}\n"
      "deadline: {start_late: run}\n"
      "no_roi: full_depth\n");
  EXPECT_EQ(c.stale_pose.kind, StaleAction::Kind::FullDepth);
  EXPECT_DOUBLE_EQ(c.pose_max_age_s, 0.5) << "max_age_s absent: the default";
  EXPECT_DOUBLE_EQ(c.confidence_tau, 1.0) << "tau 1 is a probability";
  EXPECT_FALSE(c.drop_if_started_late);
  EXPECT_FALSE(c.no_roi_skip);
}

TEST(FallbackConfig, RelativeContextsFileResolvesAgainstBaseDir) {
  const navee::test::TempDir dir;
  write_text(dir / "maps/ctx.yaml", "contexts:\n  school_zone: [pedestrian]\n  open_road: [vehicle, animal]\n");
  const FallbackConfig c = parse_fallbacks("missing_context:\n  contexts: maps/ctx.yaml\n  tasks: [vehicle]\n", dir.path());
  EXPECT_EQ(c.context_default_tasks,
            (ContextTasks{{"school_zone", {"pedestrian"}}, {"open_road", {"vehicle", "animal"}}}));
  EXPECT_EQ(c.default_tasks, std::vector<std::string>{"vehicle"});
}

TEST(FallbackConfig, LoadResolvesAgainstTheFilesFolder) {
  const navee::test::TempDir dir;
  write_text(dir / "conf/ctx.yaml", "contexts:\n  crosswalk: [pedestrian, cyclist]\n");
  write_text(dir / "conf/fallbacks.yaml",
        "stale_pose:\n  action: table\n  table: exits-conservative.yaml\nmissing_context:\n  contexts: ctx.yaml\n");
  const FallbackConfig c = load_fallback_config(dir / "conf/fallbacks.yaml");
  EXPECT_EQ(c.source, (dir / "conf/fallbacks.yaml").string());
  EXPECT_EQ(c.stale_pose.table, dir / "conf/exits-conservative.yaml");
  EXPECT_EQ(c.context_default_tasks, (ContextTasks{{"crosswalk", {"pedestrian", "cyclist"}}}));
}

TEST(FallbackConfig, UnknownKeysNameLineAndTheAllowedKeys) {
  EXPECT_EQ(fallbacks_error("no_roi: skip\nstale_poses: {max_age_s: 1}\n"),
            "fb.yaml:2: stale_poses: unknown key (expected one of: stale_pose, stale_route, missing_context, "
            "confidence, deadline, no_roi)");
  EXPECT_EQ(fallbacks_error("stale_pose:\n  max_age_s: 1\n  max_age_ms: 1000\n"),
            "fb.yaml:3: stale_pose.max_age_ms: unknown key (expected one of: max_age_s, action, table)");
  EXPECT_EQ(fallbacks_error("deadline:\n  queue: 2\n"),
            "fb.yaml:2: deadline.queue: unknown key (expected one of: deadline_ms, queue_capacity, start_late)");
  EXPECT_EQ(fallbacks_error("confidence: {tau: 0.5, steps: 2}\n"),
            "fb.yaml:1: confidence.steps: unknown key (expected one of: tau, step)");
  EXPECT_EQ(fallbacks_error("missing_context:\n  task: [vehicle]\n"),
            "fb.yaml:2: missing_context.task: unknown key (expected one of: contexts, tasks)");
}

TEST(FallbackConfig, NumbersAreChecked) {
  EXPECT_EQ(fallbacks_error("stale_pose:\n  max_age_s: -0.5\n"),
            "fb.yaml:2: stale_pose.max_age_s: expected a number >= 0, got -0.5");
  EXPECT_EQ(fallbacks_error("stale_route:\n  max_age_s: soon\n"),
            "fb.yaml:2: stale_route.max_age_s: expected a number >= 0, got 'soon'");
  EXPECT_EQ(fallbacks_error("confidence:\n  tau: 1.5\n"),
            "fb.yaml:2: confidence.tau: expected a probability in [0, 1], got 1.5");
  EXPECT_EQ(fallbacks_error("confidence:\n  tau: 0.5\n  step: 1.5\n"),
            "fb.yaml:3: confidence.step: expected a whole number >= 0, got 1.5");
  EXPECT_EQ(fallbacks_error("deadline:\n  queue_capacity: 0\n"),
            "fb.yaml:2: deadline.queue_capacity: expected a whole number >= 1, got 0");
  EXPECT_EQ(fallbacks_error("deadline:\n  queue_capacity: 1e20\n"),
            "fb.yaml:2: deadline.queue_capacity: expected a whole number >= 1, got 1e20");
  EXPECT_EQ(fallbacks_error("deadline:\n  deadline_ms: -1\n"),
            "fb.yaml:2: deadline.deadline_ms: expected a number >= 0, got -1");
  EXPECT_EQ(fallbacks_error("deadline:\n  deadline_ms: .nan\n"),
            "fb.yaml:2: deadline.deadline_ms: expected a number >= 0, got nan");
}

TEST(FallbackConfig, ActionsAreChecked) {
  EXPECT_EQ(fallbacks_error("stale_pose:\n  action: sometimes\n"),
            "fb.yaml:2: stale_pose.action: expected full_depth | table, got 'sometimes'");
  EXPECT_EQ(fallbacks_error("stale_route:\n  max_age_s: 1\n  action: table\n"),
            "fb.yaml:2: stale_route.table: action: table needs `table: FILE` (a conservative exit table)");
  EXPECT_EQ(fallbacks_error("stale_pose:\n  action: full_depth\n  table: exits-conservative.yaml\n"),
            "fb.yaml:3: stale_pose.table: given, but action is full_depth (set action: table)");
  EXPECT_EQ(fallbacks_error("stale_pose:\n  table: exits-conservative.yaml\n"),
            "fb.yaml:2: stale_pose.table: given, but action is full_depth (set action: table)")
      << "action absent is full_depth";
  EXPECT_EQ(fallbacks_error("stale_pose:\n  action: table\n  table: ''\n"),
            "fb.yaml:3: stale_pose.table: expected a file path");
  EXPECT_EQ(fallbacks_error("deadline:\n  start_late: later\n"),
            "fb.yaml:2: deadline.start_late: expected run | drop, got 'later'");
  EXPECT_EQ(fallbacks_error("no_roi: crop\n"), "fb.yaml:1: no_roi: expected full_depth | skip, got 'crop'");
  EXPECT_EQ(fallbacks_error("stale_pose: full_depth\n"), "fb.yaml:1: stale_pose: expected a mapping");
}

TEST(FallbackConfig, TaskListsAreChecked) {
  EXPECT_EQ(fallbacks_error("missing_context:\n  tasks: [vehicle, pedestrian, vehicle]\n"),
            "fb.yaml:2: missing_context.tasks: task 'vehicle' is listed twice");
  EXPECT_EQ(fallbacks_error("missing_context:\n  tasks: vehicle\n"),
            "fb.yaml:2: missing_context.tasks: expected a list of task ids");
  EXPECT_EQ(fallbacks_error("missing_context:\n  tasks:\n    - vehicle\n    - [cyclist]\n"),
            "fb.yaml:4: missing_context.tasks: expected a task id");
}

TEST(FallbackConfig, MissingContextsFileNamesTheKeyAndThePath) {
  const navee::test::TempDir dir;
  const std::string e = fallbacks_error("missing_context:\n  contexts: nowhere.yaml\n", dir.path());
  EXPECT_EQ(e, "fb.yaml:2: missing_context.contexts: cannot open " + (dir / "nowhere.yaml").string() +
                   " (the scene context -> tasks map)");
}

TEST(FallbackConfig, ContextsFileErrorsNameThatFile) {
  const navee::test::TempDir dir;
  write_text(dir / "ctx.yaml", "contexts:\n  crosswalk: [pedestrian, pedestrian]\n");
  EXPECT_EQ(fallbacks_error("missing_context: {contexts: ctx.yaml}\n", dir.path()),
            (dir / "ctx.yaml").string() + ":2: contexts.crosswalk: task 'pedestrian' is listed twice");
  write_text(dir / "ctx2.yaml", "contexts: [crosswalk]\n");
  EXPECT_EQ(error_of([&] { load_context_tasks(dir / "ctx2.yaml"); }),
            (dir / "ctx2.yaml").string() + ":1: contexts: expected a mapping of scene context -> task list");
  write_text(dir / "ctx3.yaml", "contexts: {crosswalk: [pedestrian]}\nzones: {}\n");
  EXPECT_EQ(error_of([&] { load_context_tasks(dir / "ctx3.yaml"); }),
            (dir / "ctx3.yaml").string() + ":2: zones: unknown key (expected one of: contexts)");
  EXPECT_EQ(error_of([&] { load_context_tasks(dir / "none.yaml"); }),
            (dir / "none.yaml").string() + ": cannot open (the scene context -> tasks map)");
}

TEST(FallbackConfig, MalformedYamlNamesSourceAndLine) {
  const std::string e = fallbacks_error("stale_pose:\n  max_age_s: [1, 2\n");
  EXPECT_EQ(e.rfind("fb.yaml:", 0), 0U) << e;
  EXPECT_EQ(error_of([] { load_fallback_config("/nonexistent/navee/fallbacks.yaml"); }),
            "/nonexistent/navee/fallbacks.yaml: cannot open (fallback configuration)");
}

}  // namespace
