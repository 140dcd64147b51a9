// The exit planner (exit_plan.hpp): a context's tasks at the table's exits, and each safety fallback —
// missing context, missing task, stale pose, stale route, a conservative table — with its name and reason;
// every bad reference refused when the planner is built.

#include <navee/runtime/exit_plan.hpp>

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "support/error_text.hpp"

namespace {

using namespace navee::runtime;
using navee::ExitTable;
using navee::ExitTableEntry;
using navee::test::error_of;

constexpr int kLayers = 32;
const std::vector<std::string> kKnown = {"vehicle", "pedestrian", "traffic_light_state", "cyclist", "animal"};
const NavigationFreshness kFresh{0.1, 1.0};

ExitTableEntry entry(const std::string& task, int exit_layer) {
  ExitTableEntry e;
  e.task = task;
  e.exit_layer = exit_layer;
  e.policy = "paper";
  return e;
}

ExitTable table() {
  ExitTable t;
  t.model.n_layers = kLayers;
  t.tasks = {entry("vehicle", 14), entry("pedestrian", 20), entry("traffic_light_state", 9), entry("cyclist", 18)};
  t.contexts = {
      {"traffic_light_zone", {"traffic_light_state", "pedestrian", "vehicle"}},
      {"open_road", {"vehicle", "animal"}},  // animal: no exit in the table
      {"parking", {}},                       // mapped, but to nothing
  };
  return t;
}

FallbackConfig config() {
  FallbackConfig c;
  c.source = "fallbacks.yaml";
  c.context_default_tasks = {{"crosswalk", {"pedestrian", "cyclist"}}};
  c.default_tasks = {"vehicle"};
  return c;
}

ExitPlanner planner(FallbackConfig c = config()) { return ExitPlanner(table(), std::move(c), kLayers, kKnown); }

struct Expected {
  std::string task;
  int exit_layer;
  std::string fallback;
  std::string reason;
};

void expect_plan(const ExitPlan& p, const std::vector<Expected>& want) {
  ASSERT_EQ(p.tasks.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("task " + std::to_string(i));
    EXPECT_EQ(p.tasks[i].task, want[i].task);
    EXPECT_EQ(p.tasks[i].exit_layer, want[i].exit_layer);
    EXPECT_EQ(p.tasks[i].fallback, want[i].fallback);
    EXPECT_EQ(p.tasks[i].reason, want[i].reason);
  }
}

TEST(ExitPlanner, ContextInTheTableRunsItsTasksInOrderAtTheirExits) {
  const ExitPlan p = planner().plan("traffic_light_zone", kFresh);
  EXPECT_EQ(p.context, "traffic_light_zone");
  expect_plan(p, {{"traffic_light_state", 9, "", ""}, {"pedestrian", 20, "", ""}, {"vehicle", 14, "", ""}});
  EXPECT_EQ(p.deepest_exit(), 20);
}

TEST(ExitPlanner, DeepestExitOfNoTasksIsZero) {
  EXPECT_EQ(ExitPlan{}.deepest_exit(), 0);
  FallbackConfig c = config();
  c.context_default_tasks.clear();
  c.default_tasks.clear();
  const ExitPlan p = planner(c).plan("nowhere", kFresh);
  EXPECT_TRUE(p.tasks.empty());
  EXPECT_EQ(p.deepest_exit(), 0);
}

TEST(ExitPlanner, MissingContextRunsItsDefaultTasksAtFullDepth) {
  const std::string why = "context 'crosswalk' has no tasks in the exit table: default tasks at full depth";
  const ExitPlan p = planner().plan("crosswalk", kFresh);
  expect_plan(p, {{"pedestrian", kLayers, "missing_context", why}, {"cyclist", kLayers, "missing_context", why}});
  EXPECT_EQ(p.deepest_exit(), kLayers);
}

TEST(ExitPlanner, ContextNamedNowhereRunsTheDefaultTasks) {
  expect_plan(planner().plan("school_zone", kFresh),
              {{"vehicle", kLayers, "missing_context",
                "context 'school_zone' has no tasks in the exit table: default tasks at full depth"}});
}

TEST(ExitPlanner, ContextMappedToNothingCountsAsMissing) {
  expect_plan(planner().plan("parking", kFresh),
              {{"vehicle", kLayers, "missing_context",
                "context 'parking' has no tasks in the exit table: default tasks at full depth"}});
  FallbackConfig c = config();
  c.context_default_tasks["parking"] = {"pedestrian"};
  expect_plan(planner(c).plan("parking", kFresh),
              {{"pedestrian", kLayers, "missing_context",
                "context 'parking' has no tasks in the exit table: default tasks at full depth"}});
}

TEST(ExitPlanner, TaskWithoutAnExitRunsAtFullDepth) {
  expect_plan(planner().plan("open_road", kFresh),
              {{"vehicle", 14, "", ""},
               {"animal", kLayers, "missing_task", "the exit table has no exit for 'animal': full depth"}});
}

TEST(ExitPlanner, StalePosePutsEveryTaskAtFullDepth) {
  const std::string why = "newest pose is 0.75 s old (limit 0.50 s): full depth";
  expect_plan(planner().plan("traffic_light_zone", {0.75, 1.0}),
              {{"traffic_light_state", kLayers, "stale_pose", why},
               {"pedestrian", kLayers, "stale_pose", why},
               {"vehicle", kLayers, "stale_pose", why}});
}

TEST(ExitPlanner, NoPoseIsStale) {
  const std::string why = "no pose received yet: full depth";
  expect_plan(planner().plan("traffic_light_zone", {std::nullopt, 1.0}),
              {{"traffic_light_state", kLayers, "stale_pose", why},
               {"pedestrian", kLayers, "stale_pose", why},
               {"vehicle", kLayers, "stale_pose", why}});
}

TEST(ExitPlanner, PoseExactlyAtTheLimitIsFresh) {
  expect_plan(planner().plan("traffic_light_zone", {0.5, 1.0}),
              {{"traffic_light_state", 9, "", ""}, {"pedestrian", 20, "", ""}, {"vehicle", 14, "", ""}});
  FallbackConfig c = config();
  c.pose_max_age_s = 0.0;
  expect_plan(planner(c).plan("open_road", {0.0, 1.0}),
              {{"vehicle", 14, "", ""},
               {"animal", kLayers, "missing_task", "the exit table has no exit for 'animal': full depth"}});
  EXPECT_EQ(planner(c).plan("open_road", {0.001, 1.0}).tasks[0].fallback, "stale_pose");
}

TEST(ExitPlanner, NoRouteIsStale) {
  const std::string why = "no route received yet: full depth";
  expect_plan(planner().plan("traffic_light_zone", {0.1, std::nullopt}),
              {{"traffic_light_state", kLayers, "stale_route", why},
               {"pedestrian", kLayers, "stale_route", why},
               {"vehicle", kLayers, "stale_route", why}});
}

TEST(ExitPlanner, OldRouteIsStaleOnlyUnderANonzeroLimit) {
  // Limit 0 (the default): a route that arrived once stays valid, however old.
  expect_plan(planner().plan("traffic_light_zone", {0.1, 1.0e6}),
              {{"traffic_light_state", 9, "", ""}, {"pedestrian", 20, "", ""}, {"vehicle", 14, "", ""}});
  FallbackConfig c = config();
  c.route_max_age_s = 2.0;
  const ExitPlanner limited = planner(c);
  expect_plan(limited.plan("traffic_light_zone", {0.1, 2.0}),
              {{"traffic_light_state", 9, "", ""}, {"pedestrian", 20, "", ""}, {"vehicle", 14, "", ""}});
  const std::string why = "route is 2.5 s old (limit 2.0 s): full depth";
  expect_plan(limited.plan("traffic_light_zone", {0.1, 2.5}),
              {{"traffic_light_state", kLayers, "stale_route", why},
               {"pedestrian", kLayers, "stale_route", why},
               {"vehicle", kLayers, "stale_route", why}});
}

TEST(ExitPlanner, StalePoseAndRouteCombine) {
  expect_plan(planner().plan("open_road", {std::nullopt, std::nullopt}),
              {{"vehicle", kLayers, "stale_pose+stale_route",
                "no pose received yet: full depth; no route received yet: full depth"},
               {"animal", kLayers, "missing_task+stale_pose+stale_route",
                "the exit table has no exit for 'animal': full depth; no pose received yet: full depth; "
                "no route received yet: full depth"}});
}

TEST(ExitPlanner, StalePoseAndMissingContextCombine) {
  const std::string why =
      "context 'crosswalk' has no tasks in the exit table: default tasks at full depth; "
      "newest pose is 1.25 s old (limit 0.50 s): full depth";
  expect_plan(planner().plan("crosswalk", {1.25, 1.0}),
              {{"pedestrian", kLayers, "missing_context+stale_pose", why},
               {"cyclist", kLayers, "missing_context+stale_pose", why}});
}

// A conservative table for stale input: vehicle deeper than the normal exit, traffic_light_state
// shallower (the normal exit stays: whichever is deeper), pedestrian absent (full depth).
ExitTable conservative() {
  ExitTable t;
  t.model.n_layers = kLayers;
  t.tasks = {entry("vehicle", 24), entry("traffic_light_state", 5)};
  return t;
}

TEST(ExitPlanner, TableActionUsesTheConservativeExitWhenDeeper) {
  FallbackConfig c = config();
  c.stale_pose = {StaleAction::Kind::Table, "/cfg/exits-conservative.yaml"};
  const ExitPlanner p(table(), c, kLayers, kKnown, conservative());
  const std::string age = "newest pose is 0.60 s old (limit 0.50 s): ";
  expect_plan(p.plan("traffic_light_zone", {0.6, 1.0}),
              {{"traffic_light_state", 9, "stale_pose", age + "kept exit 9 (deeper than exit 5 of exits-conservative.yaml)"},
               {"pedestrian", kLayers, "stale_pose", age + "full depth"},
               {"vehicle", 24, "stale_pose", age + "exit 24 of exits-conservative.yaml"}});
  // Fresh: the conservative table plays no part.
  expect_plan(p.plan("traffic_light_zone", kFresh),
              {{"traffic_light_state", 9, "", ""}, {"pedestrian", 20, "", ""}, {"vehicle", 14, "", ""}});
}

TEST(ExitPlanner, TableActionForStaleRoute) {
  FallbackConfig c = config();
  c.stale_route = {StaleAction::Kind::Table, "tables/route-conservative.yaml"};
  const ExitPlanner p(table(), c, kLayers, kKnown, std::nullopt, conservative());
  const std::string why = "no route received yet: ";
  expect_plan(p.plan("open_road", {0.1, std::nullopt}),
              {{"vehicle", 24, "stale_route", why + "exit 24 of route-conservative.yaml"},
               {"animal", kLayers, "missing_task+stale_route",
                "the exit table has no exit for 'animal': full depth; " + why + "full depth"}});
  // Stale pose still goes to full depth: its action is full_depth.
  EXPECT_EQ(p.plan("open_road", {std::nullopt, 1.0}).tasks[0].exit_layer, kLayers);
}

TEST(ExitPlanner, PlanFreshNeverAddsStaleFallbacks) {
  FallbackConfig c = config();
  c.pose_max_age_s = 0.0;
  c.route_max_age_s = 0.5;
  const ExitPlanner p = planner(c);
  expect_plan(p.plan_fresh("traffic_light_zone"),
              {{"traffic_light_state", 9, "", ""}, {"pedestrian", 20, "", ""}, {"vehicle", 14, "", ""}});
  // The context fallbacks still apply: they do not depend on freshness.
  expect_plan(p.plan_fresh("crosswalk"),
              {{"pedestrian", kLayers, "missing_context",
                "context 'crosswalk' has no tasks in the exit table: default tasks at full depth"},
               {"cyclist", kLayers, "missing_context",
                "context 'crosswalk' has no tasks in the exit table: default tasks at full depth"}});
  EXPECT_EQ(p.plan_fresh("open_road").tasks[1].fallback, "missing_task");
}

TEST(ExitPlanner, AccessorsKeepWhatWasGiven) {
  const ExitPlanner p = planner();
  EXPECT_EQ(p.n_layers(), kLayers);
  EXPECT_EQ(p.table(), table());
  EXPECT_EQ(p.config().source, "fallbacks.yaml");
  EXPECT_EQ(p.config().default_tasks, std::vector<std::string>{"vehicle"});
}

TEST(ExitPlanner, UnknownTasksAreRefusedNamingWhere) {
  ExitTable t = table();
  t.contexts["open_road"].push_back("lidar_blob");
  EXPECT_EQ(error_of([&] { ExitPlanner(t, config(), kLayers, kKnown); }),
            "exit table contexts.open_road: task 'lidar_blob' has no definition (check --tasks)");

  FallbackConfig c = config();
  c.context_default_tasks["crosswalk"].push_back("wheelchair");
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown); }),
            "fallbacks.yaml: missing_context.contexts.crosswalk: task 'wheelchair' has no definition (check --tasks)");

  c = config();
  c.default_tasks = {"vehicle", "tram"};
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown); }),
            "fallbacks.yaml: missing_context.tasks: task 'tram' has no definition (check --tasks)");

  EXPECT_EQ(error_of([&] { ExitPlanner(table(), config(), kLayers, {"vehicle", "pedestrian"}); }),
            "exit table contexts.open_road: task 'animal' has no definition (check --tasks)");
}

TEST(ExitPlanner, ExitLayersOutsideTheModelAreRefused) {
  for (const int bad : {0, -3, kLayers + 1}) {
    SCOPED_TRACE(bad);
    ExitTable t = table();
    t.tasks[1].exit_layer = bad;
    EXPECT_EQ(error_of([&] { ExitPlanner(t, config(), kLayers, kKnown); }),
              "exit table: task 'pedestrian' exit layer " + std::to_string(bad) +
                  " is outside 1 .. 32 (the model's blocks)");
  }
  ExitTable edge = table();
  edge.tasks[0].exit_layer = 1;
  edge.tasks[1].exit_layer = kLayers;
  EXPECT_EQ(error_of([&] { ExitPlanner(edge, config(), kLayers, kKnown); }), "") << "1 and n_layers are valid";
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), config(), 0, kKnown); }), "exit planner: the model has 0 blocks");
}

TEST(ExitPlanner, ConservativeTableExitsAreChecked) {
  ExitTable bad = conservative();
  bad.tasks[0].exit_layer = kLayers + 1;
  FallbackConfig c = config();
  c.stale_pose = {StaleAction::Kind::Table, "/cfg/exits-conservative.yaml"};
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown, bad); }),
            "/cfg/exits-conservative.yaml: task 'vehicle' exit layer 33 is outside 1 .. 32 (the model's blocks)");
  c = config();
  c.stale_route = {StaleAction::Kind::Table, "/cfg/route.yaml"};
  bad.tasks[0].exit_layer = 0;
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown, std::nullopt, bad); }),
            "/cfg/route.yaml: task 'vehicle' exit layer 0 is outside 1 .. 32 (the model's blocks)");
}

TEST(ExitPlanner, TableActionNeedsALoadedTable) {
  FallbackConfig c = config();
  c.stale_pose = {StaleAction::Kind::Table, "/cfg/exits-conservative.yaml"};
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown); }),
            "fallbacks.yaml: stale_pose.action is table, but no conservative table was loaded "
            "(/cfg/exits-conservative.yaml)");
  // A table for the route does not stand in for the pose's.
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown, std::nullopt, conservative()); }),
            "fallbacks.yaml: stale_pose.action is table, but no conservative table was loaded "
            "(/cfg/exits-conservative.yaml)");
  c = config();
  c.stale_route = {StaleAction::Kind::Table, "/cfg/route.yaml"};
  EXPECT_EQ(error_of([&] { ExitPlanner(table(), c, kLayers, kKnown, conservative()); }),
            "fallbacks.yaml: stale_route.action is table, but no conservative table was loaded (/cfg/route.yaml)");
}

}  // namespace
