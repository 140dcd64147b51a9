// `navee tasks check` and `navee tasks list` as a user runs them: the built binary, through a shell.

#include "support/fixture_paths.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using navee::test::kTextModel;

using navee::test::CommandResult;
using navee::test::navee_binary;
using navee::test::contains;
using navee::test::run_navee;
using navee::test::write_text;

// This file is tests/cli/<name>.cpp: the project root is two folders up.
std::string shipped_tasks_dir() {
  return (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "tasks").string();
}


TEST(CliTasks, CheckTheShippedTasksUnderLlama2) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_BINARY();
  const CommandResult r = run_navee({"tasks", "check", shipped_tasks_dir(), "--model", navee::test::shared_path(kTextModel).string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "7 tasks valid")) << r.out;
  EXPECT_TRUE(contains(r.out, "traffic_light_state")) << r.out;
  EXPECT_TRUE(contains(r.out, "\u2581Yes (3869)")) << r.out;  // each form's first-token piece and id
  EXPECT_TRUE(contains(r.out, "\u2581Y (612) ellow")) << r.out;  // and all its pieces
}

TEST(CliTasks, CheckWithoutAModelValidatesOnly) {
  NAVEE_REQUIRE_BINARY();
  const CommandResult r = run_navee({"tasks", "check", shipped_tasks_dir() + "/bosch.yaml"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "1 task valid")) << r.out;
}

TEST(CliTasks, CheckRefusesASharedFirstTokenAndListsEveryFailingTask) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_BINARY();
  navee::test::TempDir dir;
  write_text(dir / "t.yaml",
             "tasks:\n"
             "  - id: vehicle_kind\n"
             "    question: \"Car or carriage?\"\n"
             "    labels: [{name: car, answers: [Car]}, {name: carriage, answers: [Carriage]}]\n"
             "  - id: fine\n"
             "    question: \"Yes or no?\"\n"
             "    labels: [{name: \"yes\", answers: [\"Yes\"]}, {name: \"no\", answers: [\"No\"]}]\n"
             "  - id: also_bad\n"
             "    question: \"Am?\"\n"
             "    labels: [{name: am, answers: [Am]}, {name: amber, answers: [Amber]}]\n");
  const CommandResult r = run_navee({"tasks", "check", (dir / "t.yaml").string(), "-m", navee::test::shared_path(kTextModel).string()});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "2 of 3 tasks failed")) << r.out;
  EXPECT_TRUE(contains(r.out, "'car'") && contains(r.out, "'carriage'")) << r.out;
  EXPECT_TRUE(contains(r.out, "'amber'")) << r.out;
  EXPECT_TRUE(contains(r.out, "scoring: sequence")) << r.out;
  EXPECT_TRUE(contains(r.out, (dir / "t.yaml").string() + ":2")) << r.out;
}

TEST(CliTasks, CheckReportsALoadErrorWithFileAndLine) {
  NAVEE_REQUIRE_BINARY();
  navee::test::TempDir dir;
  write_text(dir / "bad.yaml", "tasks:\n  - id: t\n    question: q\n    scoring: best\n    labels: [{name: a, answers: [A]}, {name: b, answers: [B]}]\n");
  const CommandResult r = run_navee({"tasks", "check", dir.path().string()});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, (dir / "bad.yaml").string() + ":4:")) << r.out;
  EXPECT_TRUE(contains(r.out, "unknown scoring mode 'best'")) << r.out;
}

TEST(CliTasks, ListShowsEveryTask) {
  NAVEE_REQUIRE_BINARY();
  const CommandResult r = run_navee({"tasks", "list", shipped_tasks_dir()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const std::string id : {"pedestrian", "cyclist", "vehicle", "animal", "waymo_person", "waymo_vehicle", "traffic_light_state"})
    EXPECT_TRUE(contains(r.out, id)) << id << " missing in: " << r.out;
  EXPECT_TRUE(contains(r.out, "labels: red, yellow, green, off")) << r.out;
  EXPECT_TRUE(contains(r.out, "7 tasks")) << r.out;
}

TEST(CliTasks, NeedsASubcommandAndPaths) {
  NAVEE_REQUIRE_BINARY();
  EXPECT_NE(run_navee({"tasks"}).exit_code, 0);
  EXPECT_NE(run_navee({"tasks", "list"}).exit_code, 0);
  const CommandResult missing = run_navee({"tasks", "list", "/nonexistent/tasks.yaml"});
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  EXPECT_TRUE(contains(missing.out, "no such task file or folder")) << missing.out;
}

}  // namespace
