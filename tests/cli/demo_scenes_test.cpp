// The demo's generated assets, through the tools' binaries as scripts/demo runs them: navee-demo-scenes
// writes frames and a manifest that loads cleanly against the shipped tasks, whose boxes sit on the
// objects they label (the lit lamp in a light's box has the label's colour), with balanced labels for every
// shipped task, and whose bytes depend only on the seed; navee-random-llama --preset tiny-llava and navee-random-mmproj make a pair that `navee run`
// answers with, and whose vocabulary scores every shipped task.

#include <navee/core/dtype.hpp>
#include <navee/ee/task.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/io/manifest.hpp>
#include <navee/model/tokenizer.hpp>

#include "support/demo_frames.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace navee {
namespace {

namespace fs = std::filesystem;

fs::path tool(const std::string& name) { return fs::path(NAVEE_BINARY_DIR) / "bin" / name; }
fs::path shipped_tasks() { return fs::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "tasks"; }

test::CommandResult run_tool(const std::string& name, const std::vector<std::string>& args) {
  return test::run_program(tool(name), args);
}

std::string read_bytes(const fs::path& p) { return test::read_text_file(p); }

ManifestLoadOptions strict_against_shipped_tasks() {
  ManifestLoadOptions o;
  o.strict = true;
  for (const TaskDefinition& t : load_tasks(shipped_tasks())) {
    std::vector<std::string> labels;
    for (const TaskLabel& l : t.labels) labels.push_back(l.name);
    o.known_labels.emplace_back(t.id, labels);
  }
  return o;
}

TEST(DemoScenes, ManifestLoadsAgainstTheShippedTasksAndBoxesHoldTheirLights) {
  test::TempDir dir;
  // Clear days, so that the lamps can be measured; the varied conditions are the library's tests' business.
  const auto r = run_tool("navee-demo-scenes", {"--out", (dir / "scenes").string(), "--frames", "8", "--seed", "3",
                                                "--clear", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;

  const Manifest m = load_manifest(dir / "scenes" / "manifest.jsonl", strict_against_shipped_tasks());
  EXPECT_TRUE(m.problems.empty()) << format_problems(m.problems);
  std::map<std::string, int> counts;
  std::map<fs::path, ImageRGB8> images;
  for (const ManifestRecord& rec : m.records) {
    ++counts[rec.task + "/" + rec.label];
    EXPECT_FALSE(rec.split_given) << rec.id << ": the loader assigns splits";
    if (!images.count(rec.image)) images.emplace(rec.image, decode_image_file(rec.image));
    const ImageRGB8& image = images.at(rec.image);
    ASSERT_EQ(image.width, 640);
    ASSERT_EQ(image.height, 360);
    if (rec.task == "waymo_person" || rec.task == "waymo_vehicle") {
      EXPECT_FALSE(rec.box) << rec.id << ": a frame-level record";
      continue;
    }
    ASSERT_TRUE(rec.box) << rec.id;
    const BoundingBox& b = *rec.box;
    ASSERT_TRUE(b.x >= 0 && b.y >= 0 && b.x + b.width <= 640 && b.y + b.height <= 360) << rec.id;
    if (rec.task != "traffic_light_state") continue;  // object boxes against pixels: tests/demo/
    // The housing is dark at its corners, and the lamps show the label.
    const uint8_t* corner = image.at(static_cast<int>(b.x) + 1, static_cast<int>(b.y) + 1);
    EXPECT_LT(std::max({corner[0], corner[1], corner[2]}), 70) << rec.id;
    if (std::min(b.width, b.height) >= 12) {
      EXPECT_EQ(test::lamps_show(image, b, rec.label), "") << rec.id;
    }
  }
  EXPECT_EQ(images.size(), 8u);
  // Two aligned blocks of 4 frames: the frame tasks exactly half yes; a "no" for every "yes" per object task.
  for (const char* task : {"waymo_person", "waymo_vehicle"}) {
    EXPECT_EQ(counts[std::string(task) + "/yes"], 4) << task;
    EXPECT_EQ(counts[std::string(task) + "/no"], 4) << task;
  }
  for (const char* task : {"pedestrian", "cyclist", "vehicle", "animal"})
    EXPECT_EQ(counts[std::string(task) + "/yes"], counts[std::string(task) + "/no"]) << task;
  // Lamp states are dealt out evenly: equal counts.
  std::vector<int> light_counts;
  for (const char* l : {"red", "yellow", "green", "off"}) light_counts.push_back(counts[std::string("traffic_light_state/") + l]);
  EXPECT_EQ(*std::max_element(light_counts.begin(), light_counts.end()),
            *std::min_element(light_counts.begin(), light_counts.end()));
}

TEST(DemoScenes, SameSeedSameBytesOtherSeedOtherScenes) {
  test::TempDir dir;
  for (const auto& [name, seed] : std::vector<std::pair<std::string, std::string>>{{"a", "5"}, {"b", "5"}, {"c", "6"}}) {
    const auto r = run_tool("navee-demo-scenes", {"--out", (dir / name).string(), "--frames", "3", "--seed", seed});
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  EXPECT_EQ(read_bytes(dir / "a" / "manifest.jsonl"), read_bytes(dir / "b" / "manifest.jsonl"));
  EXPECT_EQ(read_bytes(dir / "a" / "frames" / "demo-0002.png"), read_bytes(dir / "b" / "frames" / "demo-0002.png"));
  EXPECT_NE(read_bytes(dir / "a" / "frames" / "demo-0002.png"), read_bytes(dir / "c" / "frames" / "demo-0002.png"));
}

TEST(DemoScenes, BadArgumentsAreRefused) {
  test::TempDir dir;
  EXPECT_NE(run_tool("navee-demo-scenes", {"--out", (dir / "x").string(), "--frames", "0"}).exit_code, 0);
  EXPECT_NE(run_tool("navee-demo-scenes", {"--frames", "2"}).exit_code, 0);  // --out is required
}

TEST(DemoModels, TinyLlavaPairAnswersAndScoresEveryShippedTask) {
  test::TempDir dir;
  const auto model = dir / "tiny-llava.gguf", mmproj = dir / "mmproj.gguf";
  auto r = run_tool("navee-random-llama", {"--preset", "tiny-llava", "--out", model.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_tool("navee-random-mmproj", {"--preset", "tiny", "--out", mmproj.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_tool("navee-demo-scenes", {"--out", (dir / "scenes").string(), "--frames", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;

  const auto file = gguf::Reader::open(model);
  EXPECT_EQ(file->require_tensor("token_embd.weight").type, DType::F16);
  const Tokenizer tokenizer = Tokenizer::from_gguf(*file);
  for (const TaskDefinition& task : load_tasks(shipped_tasks())) {
    const LabelForms forms = tokenize_labels(task, tokenizer);  // throws when two labels share a first token
    for (const auto& tokens : forms.tokens) EXPECT_EQ(tokens.size(), 1u) << task.id;
  }

  r = test::run_navee({"run", "--model", model.string(), "--mmproj", mmproj.string(), "--image",
                       (dir / "scenes" / "frames" / "demo-0000.png").string(), "--prompt",
                       "What colour is the traffic light showing?", "-n", "4", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // The time split the demo shows.
  for (const char* part : {"preprocessing", "vision", "prefill", "decode"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " missing from:\n" << r.out;
}

TEST(DemoModels, VocabularyFlagAndMmprojVariants) {
  test::TempDir dir;
  auto r = run_tool("navee-random-llama", {"--preset", "tiny", "--type", "f16", "--vocab", "demo", "--layers", "2",
                                           "--out", (dir / "t.gguf").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NO_THROW(Tokenizer::from_gguf(*gguf::Reader::open(dir / "t.gguf")));
  r = run_tool("navee-random-llama", {"--preset", "tiny", "--type", "f16", "--vocab", "none", "--layers", "2",
                                      "--out", (dir / "n.gguf").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(gguf::Reader::open(dir / "n.gguf")->find("tokenizer.ggml.model"), nullptr);
  EXPECT_NE(run_tool("navee-random-llama", {"--vocab", "gpt2", "--out", (dir / "x.gguf").string()}).exit_code, 0);

  r = run_tool("navee-random-mmproj", {"--preset", "tiny", "--llava15", "--out", (dir / "m15.gguf").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_tool("navee-random-mmproj", {"--preset", "tiny", "--out", (dir / "m16.gguf").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(gguf::Reader::open(dir / "m15.gguf")->find_tensor("model.image_newline"), nullptr);
  EXPECT_NE(gguf::Reader::open(dir / "m16.gguf")->find_tensor("model.image_newline"), nullptr);
  EXPECT_NE(run_tool("navee-random-mmproj", {"--preset", "vit-h", "--out", (dir / "y.gguf").string()}).exit_code, 0);
}

}  // namespace
}  // namespace navee
