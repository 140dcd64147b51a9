// navee profile / profile merge / select / report end to end on the tiny fixtures, and the equivalences
// the profiler promises: shards + merge, mpirun ranks, and a killed run resumed all give the profile of one
// uninterrupted process.

#include "support/profiling_fixture.hpp"
#include "support/run_command.hpp"

#include <navee/ee/exit_table.hpp>
#include <navee/ee/profile.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <thread>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace navee {
namespace {

using test::run_navee;
using test::shared_path;

struct ProfileCli {
  test::TempDir dir;
  explicit ProfileCli(int n_records) {
    test::write_text(dir / "tasks.yaml", test::kProfilerTasksYaml);
    test::write_text(dir / "manifest.jsonl", test::profiler_manifest_jsonl(n_records));
  }
  std::vector<std::string> profile_args(const std::string& out) const {
    return {"profile", "--model", shared_path(test::kTextModel).string(), "--mmproj", shared_path(test::kMmproj15).string(),
            "--tasks", (dir / "tasks.yaml").string(), "--manifest", (dir / "manifest.jsonl").string(),
            "--out", (dir / out).string(), "--threads", "1"};
  }
  std::vector<std::string> profile_args(const std::string& out, std::vector<std::string> extra) const {
    auto a = profile_args(out);
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

#define REQUIRE_FIXTURES()                \
  NAVEE_REQUIRE_SHARED(test::kTextModel); \
  NAVEE_REQUIRE_SHARED(test::kMmproj15);  \
  NAVEE_REQUIRE_SHARED("fixtures/images/portrait450x1000.jpg")

using test::read_text_file;

// Everything a profile says about the data (not the shard bookkeeping or timing).
void expect_same_results(const Profile& a, const Profile& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.manifest_sha256, b.manifest_sha256);
  EXPECT_EQ(a.tasks, b.tasks);
  EXPECT_EQ(a.n_layers, b.n_layers);
  EXPECT_EQ(a.records_total, b.records_total);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t i = 0; i < a.samples.size(); ++i) EXPECT_EQ(a.samples[i], b.samples[i]) << "sample " << i;
}

TEST(ProfileCommand, ProfileSelectReportEndToEnd) {
  REQUIRE_FIXTURES();
  ProfileCli c(12);
  auto r = run_navee(c.profile_args("profile.json", {"--csv", (c.dir / "counts.csv").string(), "--latency", "every",
                                                     "--latency-repeats", "1"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Profile p = load_profile((c.dir / "profile.json").string());
  EXPECT_EQ(p.samples.size(), 12u);
  EXPECT_EQ(p.latency.size(), 8u);
  for (const auto& l : p.latency) EXPECT_GT(l.prefill_ms, 0) << "exit " << l.exit_layer;
  EXPECT_NE(read_text_file(c.dir / "counts.csv").find("pedestrian"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(c.dir / "profile.json.checkpoint")) << "a finished run leaves no checkpoint";

  r = run_navee({"select", "--profile", (c.dir / "profile.json").string(), "--policy", "tolerance", "--epsilon", "0.1",
                 "--out", (c.dir / "exits.yaml").string(), "--contexts", ""});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const ExitTable table = load_exit_table(c.dir / "exits.yaml");
  const auto no_map = run_navee({"select", "--profile", (c.dir / "profile.json").string(), "--contexts",
                                 (c.dir / "missing-map.yaml").string()});
  EXPECT_NE(no_map.exit_code, 0);
  EXPECT_NE(no_map.out.find("missing-map.yaml"), std::string::npos) << no_map.out;
  EXPECT_EQ(table.tasks.size(), 3u);
  for (const auto& e : table.tasks) {
    EXPECT_GE(e.exit_layer, 1);
    EXPECT_LE(e.exit_layer, 8);
    EXPECT_NE(r.out.find(e.task), std::string::npos) << r.out;
  }

  // The runtime side: `navee run --task` at the table's exit, refused for other model files.
  const ExitTableEntry& ped = table.entry("pedestrian");
  const std::vector<std::string> run_args = {"run", "--model", shared_path(test::kTextModel).string(), "--mmproj",
                                             shared_path(test::kMmproj15).string(), "--image",
                                             shared_path("fixtures/images/tile336.png").string(), "--task", "pedestrian",
                                             "--tasks", (c.dir / "tasks.yaml").string(), "--exit-table",
                                             (c.dir / "exits.yaml").string(), "-n", "2", "-t", "1"};
  r = run_navee(run_args);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(fmt::format("task pedestrian at exit {} of 8", ped.exit_layer)), std::string::npos) << r.out;
  auto other = run_args;
  other[4] = shared_path("fixtures/models/tiny-llava16-mmproj-f16.gguf").string();
  r = run_navee(other);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("sha256"), std::string::npos) << r.out;

  r = run_navee({"report", "--profile", (c.dir / "profile.json").string(), "--out", (c.dir / "report.html").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string html = read_text_file(c.dir / "report.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("pedestrian"), std::string::npos);
  EXPECT_NE(r.out.find("pedestrian"), std::string::npos) << r.out;
}

TEST(ProfileCommand, ShardsMergedEqualOneRun) {
  REQUIRE_FIXTURES();
  ProfileCli c(9);
  ASSERT_EQ(run_navee(c.profile_args("whole.json", {"--latency", "none"})).exit_code, 0);
  for (int i = 0; i < 2; ++i) {
    const auto r = run_navee(c.profile_args(fmt::format("part{}.json", i), {"--latency", "none", "--shard", fmt::format("{}/2", i)}));
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  const auto r = run_navee({"profile", "merge", (c.dir / "part1.json").string(), (c.dir / "part0.json").string(), "--out",
                            (c.dir / "merged.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  expect_same_results(load_profile((c.dir / "merged.json").string()), load_profile((c.dir / "whole.json").string()));

  const auto twice = run_navee({"profile", "merge", (c.dir / "part0.json").string(), (c.dir / "part0.json").string(),
                                "--out", (c.dir / "bad.json").string()});
  EXPECT_NE(twice.exit_code, 0) << twice.out;
}

TEST(ProfileCommand, MpirunRanksGiveTheProfileOfOneProcess) {
  REQUIRE_FIXTURES();
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed (openmpi-bin)";
  ProfileCli c(9);
  ASSERT_EQ(run_navee(c.profile_args("whole.json", {"--latency", "none"})).exit_code, 0);
  std::string cmd = fmt::format("mpirun --allow-run-as-root --oversubscribe -np 2 {}", test::shell_quote(test::navee_binary().string()));
  for (const auto& a : c.profile_args("mpi.json", {"--latency", "none"})) cmd += fmt::format(" {}", test::shell_quote(a));
  cmd += " 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_EQ(rc, 0) << cmd;
  const Profile mpi = load_profile((c.dir / "mpi.json").string());
  const Profile whole = load_profile((c.dir / "whole.json").string());
  expect_same_results(mpi, whole);
  // The two ranks' shards 0/2 and 1/2 cover every record: the merge records them as the whole run does.
  EXPECT_EQ(mpi.shards, whole.shards);
}

// A process killed with SIGKILL (no chance to clean up) resumes from its last checkpoint.
TEST(ProfileCommand, KilledRunResumesToTheIdenticalProfile) {
  REQUIRE_FIXTURES();
  ProfileCli c(30);
  ASSERT_EQ(run_navee(c.profile_args("whole.json", {"--latency", "none"})).exit_code, 0);

  const auto args = c.profile_args("killed.json", {"--latency", "none", "--checkpoint-every", "0"});
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<std::string> argv_s = {test::navee_binary().string()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const auto checkpoint = c.dir / "killed.json.checkpoint";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!std::filesystem::exists(checkpoint) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  const size_t partial = load_profile(checkpoint.string()).samples.size();
  EXPECT_GE(partial, 1u);
  EXPECT_LT(partial, 30u);

  const auto r = run_navee(c.profile_args("killed.json", {"--latency", "none", "--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  expect_same_results(load_profile((c.dir / "killed.json").string()), load_profile((c.dir / "whole.json").string()));
}

TEST(ProfileCommand, BadInputsAreClearErrors) {
  REQUIRE_FIXTURES();
  ProfileCli c(2);
  auto r = run_navee(c.profile_args("x.json", {"--shard", "2/2"}));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--shard"), std::string::npos) << r.out;
  r = run_navee({"select", "--profile", (c.dir / "missing.json").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("missing.json"), std::string::npos) << r.out;
  r = run_navee({"select", "--profile", (c.dir / "missing.json").string(), "--policy", "best"});
  EXPECT_NE(r.exit_code, 0);
}

}  // namespace
}  // namespace navee
