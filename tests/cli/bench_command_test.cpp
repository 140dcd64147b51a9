// `navee bench` on tiny random files: the llama-bench rows at each thread count, the JSON lines that
// scripts/bench-peer reads, memory, and that an idle pool sleeps rather than spins between two calls.

#include <navee/model/random_clip.hpp>
#include <navee/model/random_llama.hpp>

#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace navee {
namespace {

using test::contains;
using test::run_navee;

std::vector<std::string> bench_lines_with(const std::string& text, const std::string& part) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (contains(line, part)) out.push_back(line);
  return out;
}

// The number after "key": in a JSON line (the command writes flat records).
double bench_number_after(const std::string& line, const std::string& key) {
  const auto at = line.find("\"" + key + "\":");
  if (at == std::string::npos) return -1;
  return std::stod(line.substr(at + key.size() + 3));
}

TEST(BenchCommand, TimesPromptAndDecodeAtEachThreadCount) {
  NAVEE_REQUIRE_BINARY();
  test::TempDir dir;
  write_random_llama(dir / "m.gguf", random_llama_preset("tiny"));
  const auto jsonl = dir / "bench.jsonl";
  const auto r = run_navee({"bench", "-m", (dir / "m.gguf").string(), "-p", "16", "-n", "4", "-t", "1,2", "-r", "2",
                            "--idle-ms", "300", "--jsonl", jsonl.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // llama-bench's table: one pp and one tg row per thread count.
  EXPECT_EQ(bench_lines_with(r.out, "pp16 |").size(), 2u) << r.out;
  EXPECT_EQ(bench_lines_with(r.out, "tg4 |").size(), 2u) << r.out;
  EXPECT_TRUE(contains(r.out, "VmHWM")) << r.out;

  const std::string records = test::read_text_file(jsonl);
  const auto text = bench_lines_with(records, "\"kind\":\"text\"");
  ASSERT_EQ(text.size(), 4u) << records;
  for (const auto& line : text) {
    EXPECT_GT(bench_number_after(line, "avg"), 0.0) << line;
    EXPECT_TRUE(contains(line, "\"samples\":[")) << line;
  }
  const auto model = bench_lines_with(records, "\"kind\":\"model\"");
  ASSERT_EQ(model.size(), 1u) << records;
  EXPECT_GT(bench_number_after(model[0], "matmul_params"), 0.0);
  EXPECT_GT(bench_number_after(model[0], "streamed_bytes"), 0.0);
  const auto memory = bench_lines_with(records, "\"kind\":\"memory\"");
  ASSERT_EQ(memory.size(), 1u) << records;
  EXPECT_GT(bench_number_after(memory[0], "vm_hwm"), 0.0);
  EXPECT_GT(bench_number_after(memory[0], "kv_cache_bytes"), 0.0);

  // A worker that spun between calls would burn about the whole 300 ms; sleeping ones use a few ms (the
  // short spin after a call, the timer wake-up).
  const auto idle = bench_lines_with(records, "\"kind\":\"idle\"");
  ASSERT_EQ(idle.size(), 1u) << records;
  EXPECT_LT(bench_number_after(idle[0], "cpu_ms"), 100.0) << idle[0];
}

TEST(BenchCommand, TimesAVisionTileAlone) {
  NAVEE_REQUIRE_BINARY();
  test::TempDir dir;
  write_random_clip(dir / "mmproj.gguf", random_clip_preset("tiny"));
  const auto r = run_navee({"bench", "--mmproj", (dir / "mmproj.gguf").string(), "-t", "1", "-r", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "clip tile")) << r.out;
  EXPECT_TRUE(contains(r.out, " ms")) << r.out;
}

TEST(BenchCommand, NeedsAModelOrAnMmproj) {
  NAVEE_REQUIRE_BINARY();
  const auto r = run_navee({"bench", "-p", "8"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(contains(r.out, "--model")) << r.out;
}

}  // namespace
}  // namespace navee
