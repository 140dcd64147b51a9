// DeepSeek-VL2 through the commands a user runs on `navee convert`'s output: a Q8_0 conversion (quantized
// routed and shared experts) scored with `navee logits` against the golden text logits, and the converted
// files answering through `navee embed-image`, `navee mm-logits` and `navee run --task` with the
// deepseek-vl2 template taken from the model's metadata, and `navee profile` / `select` / `run --exit-table`.

#include "support/compare.hpp"
#include "support/param_names.hpp"
#include "support/profiling_fixture.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <navee/ee/exit_table.hpp>
#include <navee/ee/profile.hpp>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace navee {
namespace {

using test::contains;
using test::run_navee;
using test::shared_path;

const std::string kFolders = "fixtures/models/deepseek-vl2/";
const std::string kGolden = "golden/deepseek_vl2/";

void write_ids(const std::filesystem::path& path, std::span<const int32_t> ids) {
  std::ofstream out(path);
  for (const int32_t id : ids) out << id << ' ';
}

class CliDsvl2 : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED(kFolders + GetParam() + "/model.safetensors");
    NAVEE_REQUIRE_SHARED(kGolden + GetParam() + "/text/logits.f32");
    NAVEE_REQUIRE_BINARY();
  }
  std::filesystem::path golden(const std::string& c) const { return shared_path(kGolden + GetParam() + "/" + c); }
  test::TempDir dir_;
};

TEST_P(CliDsvl2, Q8ZeroConversionScoresTheGoldenTextPrompt) {
  const std::string model = (dir_ / "q8.gguf").string();
  const auto conv = run_navee({"convert", shared_path(kFolders + GetParam()).string(), "--out", model, "--type", "q8_0"});
  ASSERT_EQ(conv.exit_code, 0) << conv.out;
  // Measured: mha max abs 0.32, cosine 0.99901, 14/17 argmax; mla 0.35, 0.99861, 13/17 (half of it is the
  // weights' rounding, half the Q8_0 rounding of the activations before each product, as in llama.cpp).
  // A misread expert slice or row block moves whole rows (cosine ~0.9 and below).
  for (const auto& [c, exit] : {std::pair<std::string, int>{"text", 0}, {"exit_k2_text", 2}}) {
    const std::string out = (dir_ / (c + ".f32")).string();
    const auto r = run_navee({"logits", "-m", model, "--tokens-file", (golden(c) / "prompt_ids.txt").string(),
                              "--exit-layer", std::to_string(exit), "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const auto want = test::read_f32_file(golden(c) / "logits.f32");
    const auto rows = static_cast<int64_t>(test::read_ids_file(golden(c) / "prompt_ids.txt").size());
    const auto cmp = test::expect_close(test::read_f32_file(out), want, rows, {0.5, 0.998, 0.7}, GetParam() + " q8_0 " + c);
    std::printf("[ info ] %s q8_0 %s: %s\n", GetParam().c_str(), c.c_str(), test::describe(cmp).c_str());
  }
}

TEST_P(CliDsvl2, ConvertedFilesAnswerThroughTheImageCommands) {
  const std::string model = (dir_ / "m.gguf").string(), mmproj = (dir_ / "p.gguf").string();
  const auto conv = run_navee({"convert", shared_path(kFolders + GetParam()).string(), "--out", model, "--mmproj-out", mmproj});
  ASSERT_EQ(conv.exit_code, 0) << conv.out;
  const std::string image = shared_path("fixtures/images/road1280x720.png").string();
  std::ifstream meta_in(golden("road1280x720") / "meta.json");
  const auto meta = nlohmann::json::parse(meta_in);
  const auto n_image = meta.at("n_image_tokens").get<int64_t>();

  const std::string rows = (dir_ / "rows.f32").string();
  const auto emb = run_navee({"embed-image", "--mmproj", mmproj, "--image", image, "-o", rows});
  ASSERT_EQ(emb.exit_code, 0) << emb.out;
  EXPECT_EQ(static_cast<int64_t>(std::filesystem::file_size(rows)), n_image * 128 * 4) << emb.out;

  // The golden prompt split around its <image> tokens, as mm-logits takes it.
  const auto ids = test::read_ids_file(golden("road1280x720") / "prompt_ids.txt");
  const auto first = meta.at("image_token_positions")[0].get<size_t>();
  const auto end = meta.at("image_token_positions")[1].get<size_t>();
  write_ids(dir_ / "prefix.txt", std::span(ids).subspan(0, first));
  write_ids(dir_ / "suffix.txt", std::span(ids).subspan(end));
  const std::string logits = (dir_ / "mm.f32").string();
  const auto mm = run_navee({"mm-logits", "-m", model, "--mmproj", mmproj, "--image", image, "--prefix-tokens",
                             (dir_ / "prefix.txt").string(), "--suffix-tokens", (dir_ / "suffix.txt").string(), "-o", logits});
  ASSERT_EQ(mm.exit_code, 0) << mm.out;
  EXPECT_EQ(static_cast<int64_t>(std::filesystem::file_size(logits)), static_cast<int64_t>(ids.size() - end) * 768 * 4);

  const auto run = run_navee({"run", "-m", model, "--mmproj", mmproj, "--image", image, "-p",
                              "Is there a pedestrian in front of the car?", "--task", "pedestrian", "--tasks",
                              std::string(NAVEE_SOURCE_DIR) + "/config/tasks", "--exit-layer", "2", "-n", "2"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(contains(run.out, "task pedestrian at exit 2 of 4")) << run.out;
  EXPECT_TRUE(contains(run.out, "1807 rows (DeepSeek-VL2, global view + 4x2 local tiles)")) << run.out;
  // The golden question through the template from the file's metadata: the golden prompt's length.
  EXPECT_TRUE(contains(run.out, "(" + std::to_string(ids.size()) + " positions)")) << run.out;
}

// The Nav-EE offline side on a converted model: profile the fixture manifest (every layer's answer per
// record, through the deepseek-vl2 template and tiling), select exits, run a task at its selected exit.
TEST_P(CliDsvl2, ProfileSelectAndRunAtTheSelectedExit) {
  NAVEE_REQUIRE_SHARED("fixtures/images/portrait450x1000.jpg");
  const std::string model = (dir_ / "m.gguf").string(), mmproj = (dir_ / "p.gguf").string();
  ASSERT_EQ(run_navee({"convert", shared_path(kFolders + GetParam()).string(), "--out", model, "--mmproj-out", mmproj}).exit_code, 0);
  test::write_text(dir_ / "tasks.yaml", test::kProfilerTasksYaml);
  test::write_text(dir_ / "manifest.jsonl", test::profiler_manifest_jsonl(8));
  auto r = run_navee({"profile", "--model", model, "--mmproj", mmproj, "--tasks", (dir_ / "tasks.yaml").string(),
                      "--manifest", (dir_ / "manifest.jsonl").string(), "--out", (dir_ / "profile.json").string(),
                      "--latency", "none", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Profile p = load_profile((dir_ / "profile.json").string());
  EXPECT_EQ(p.samples.size(), 8u);
  EXPECT_EQ(p.n_layers, 4);
  r = run_navee({"select", "--profile", (dir_ / "profile.json").string(), "--policy", "tolerance", "--epsilon", "0.1",
                 "--out", (dir_ / "exits.yaml").string(), "--contexts", ""});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const ExitTable table = load_exit_table(dir_ / "exits.yaml");
  const int exit = table.entry("pedestrian").exit_layer;
  EXPECT_GE(exit, 1);
  EXPECT_LE(exit, 4);
  r = run_navee({"run", "-m", model, "--mmproj", mmproj, "--image", shared_path("fixtures/images/tile336.png").string(),
                 "--task", "pedestrian", "--tasks", (dir_ / "tasks.yaml").string(), "--exit-table",
                 (dir_ / "exits.yaml").string(), "-n", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "task pedestrian at exit " + std::to_string(exit) + " of 4")) << r.out;
}

INSTANTIATE_TEST_SUITE_P(Checkpoints, CliDsvl2, ::testing::Values("tiny-dsvl2-mha", "tiny-dsvl2-mla"),
                         test::name_param);

}  // namespace
}  // namespace navee
