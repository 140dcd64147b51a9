// The DeepSeekMoE decoder (arch `deepseek`: MHA like DeepSeek-VL2-Tiny; `deepseek2`: MLA like -Small)
// against ../shared/golden/deepseek_vl2 (a float64 numpy port of the reference code on the BF16 fixture
// checkpoints) with golden/README.md's tolerances: text logits and every block's residual, exit K=2 (the
// first two blocks, then the model's own norm + head) and the lens, the three image prompts with the
// golden image rows fed as embeddings, and decoding through the KV cache.
//
// The text GGUFs are written from the fixture folders by tests/support/dsvl2_text_gguf.hpp with the layout
// of docs/deepseek-vl2.md, so this checks the decoder on its own; the converter's round trip is tested
// with the converter.

#include "support/compare.hpp"
#include "support/dsvl2_prompt.hpp"
#include "support/dsvl2_text_gguf.hpp"
#include "support/param_names.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <navee/model/decoder_session.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

namespace navee {
namespace {

using test::read_f32_file;
using test::read_ids_file;
using test::shared_path;

const std::string kDsGolden = "golden/deepseek_vl2/";
const std::string kDsFixtures = "fixtures/models/deepseek-vl2/";

// One GGUF per checkpoint and weight type for the whole test program (writing takes ~50 ms).
std::shared_ptr<const LlamaModel> ds_model(const std::string& ckpt, DType type = DType::F32) {
  static std::map<std::string, std::shared_ptr<const LlamaModel>> cache;
  static const auto dir = std::filesystem::temp_directory_path() / ("navee-dsvl2-" + std::to_string(::getpid()));
  const std::string key = ckpt + "-" + std::string(dtype_name(type));
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  std::filesystem::create_directories(dir);
  const auto path = dir / (key + ".gguf");
  test::write_dsvl2_text_gguf(shared_path(kDsFixtures + ckpt), path, type);
  auto model = LlamaModel::load(path);
  std::filesystem::remove(path);  // the map keeps the data
  return cache[key] = model;
}

struct DsRun {
  std::vector<float> logits;              // [n][n_vocab], every position
  std::vector<std::vector<float>> l_out;  // per block: [n][n_embd]
  int64_t n = 0;
};

// The golden prompt, with the golden image rows in place of its <image> tokens.
DsRun ds_eval(DecoderSession& s, const std::filesystem::path& dir, int exit_layer) {
  const auto prompt = test::dsvl2_prompt(dir);
  DsRun r;
  r.l_out.resize(static_cast<size_t>(exit_layer == 0 ? s.max_depth() : exit_layer));
  const LayerObserver keep = [&](int layer, std::span<const float> residual, int64_t) {
    auto& dst = r.l_out[static_cast<size_t>(layer)];
    dst.insert(dst.end(), residual.begin(), residual.end());
  };
  EvalRequest req;
  req.exit_layer = exit_layer;
  req.logits = LogitsFor::All;
  req.observer = &keep;
  const auto rows = prompt.image_case.empty() ? std::vector<float>{}
                                              : read_f32_file(dir.parent_path() / prompt.image_case / "image_rows.f32");
  r.logits = test::eval_dsvl2_prompt(s, prompt, rows, req);
  r.n = static_cast<int64_t>(prompt.ids.size());
  return r;
}

SessionOptions ds_options() {
  SessionOptions o;
  o.n_ctx = 2048;
  o.n_threads = 2;
  return o;
}

class DeepseekGolden : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED(kDsGolden + GetParam());
    NAVEE_REQUIRE_SHARED(kDsFixtures + GetParam() + "/model.safetensors");
  }
  std::filesystem::path golden(const std::string& c) const { return shared_path(kDsGolden + GetParam() + "/" + c); }
};

TEST_P(DeepseekGolden, TextLogitsAndEveryBlock) {
  auto model = ds_model(GetParam());
  EXPECT_EQ(model->hparams().architecture, GetParam().ends_with("mla") ? "deepseek2" : "deepseek");
  DecoderSession s(model, ds_options());
  const auto r = ds_eval(s, golden("text"), 0);
  const auto c = test::expect_close(r.logits, read_f32_file(golden("text") / "logits.f32"), r.n, {}, "text logits");
  std::printf("[ info ] %s text: %s\n", GetParam().c_str(), test::describe(c).c_str());
  for (int l = 0; l < model->n_layer(); ++l)
    test::expect_close_to_scale(r.l_out[static_cast<size_t>(l)],
                                read_f32_file(golden("text") / ("l_out_" + std::to_string(l) + ".f32")), r.n,
                                "text l_out_" + std::to_string(l));
}

TEST_P(DeepseekGolden, ExitAtTwoIsTheTruncatedModelAndTheLens) {
  auto model = ds_model(GetParam());
  for (const std::string c : {"exit_k2_text", "exit_k2_tile336"}) {
    DecoderSession s(model, ds_options());
    const bool image = c != "exit_k2_text";
    const auto r = ds_eval(s, golden(c), 2);
    test::expect_close(r.logits, read_f32_file(golden(c) / "logits.f32"), r.n, {}, c + " logits");
    for (int l = 0; l < 2; ++l) {
      const auto want = read_f32_file(golden(c) / ("l_out_" + std::to_string(l) + (image ? "_last8" : "") + ".f32"));
      const auto& got = r.l_out[static_cast<size_t>(l)];
      const auto rows = static_cast<int64_t>(want.size()) / model->n_embd();
      test::expect_close_to_scale(std::span(got).subspan(got.size() - want.size()), want, rows,
                                  c + " l_out_" + std::to_string(l));
    }
    if (image) continue;
    // The all-layer lens on the full model: its row for block 1 is the exit-2 head at the last position,
    // bit for bit (the same blocks on the same inputs, then the same head).
    DecoderSession full(model, ds_options());
    const auto ids = read_ids_file(golden(c) / "prompt_ids.txt");
    const auto lens = full.eval_tokens_all_layers(ids);
    ASSERT_EQ(static_cast<int64_t>(lens.size()), model->n_layer() * model->n_vocab());
    const auto last = std::span(r.logits).subspan(r.logits.size() - static_cast<size_t>(model->n_vocab()));
    EXPECT_TRUE(std::equal(last.begin(), last.end(), lens.begin() + model->n_vocab()));
  }
}

TEST_P(DeepseekGolden, ImagePromptsWithGoldenRows) {
  auto model = ds_model(GetParam());
  for (const std::string c : {"tile336", "portrait450x1000", "road1280x720"}) {
    DecoderSession s(model, ds_options());
    const auto r = ds_eval(s, golden(c), 0);
    const auto cmp = test::expect_close(r.logits, read_f32_file(golden(c) / "logits.f32"), r.n, {}, c + " logits");
    std::printf("[ info ] %s %s: %s\n", GetParam().c_str(), c.c_str(), test::describe(cmp).c_str());
    for (int l = 0; l < model->n_layer(); ++l) {
      const auto want = read_f32_file(golden(c) / ("l_out_" + std::to_string(l) + "_last8.f32"));
      const auto& got = r.l_out[static_cast<size_t>(l)];
      test::expect_close_to_scale(std::span(got).subspan(got.size() - want.size()), want, 8,
                                  c + " l_out_" + std::to_string(l));
    }
  }
}

TEST_P(DeepseekGolden, DecodingThroughTheCacheMatchesOneBatch) {
  auto model = ds_model(GetParam());
  const auto ids = read_ids_file(golden("text") / "prompt_ids.txt");
  DecoderSession batch(model, ds_options());
  EvalRequest all;
  all.logits = LogitsFor::All;
  const auto want = batch.eval_tokens(ids, all);
  DecoderSession step(model, ds_options());
  const auto nv = static_cast<size_t>(model->n_vocab());
  step.eval_tokens(std::span(ids).subspan(0, 5), all);
  for (size_t i = 5; i < ids.size(); ++i) {
    const auto got = step.eval_tokens(std::span(ids).subspan(i, 1));
    const auto c = test::compare_rows(got, std::span(want).subspan(i * nv, nv), 1);
    EXPECT_LE(c.max_abs, 1e-4) << "position " << i;
  }
  // Rolling back to a prefix and re-running gives the same logits.
  step.truncate(8);
  const auto again = step.eval_tokens(std::span(ids).subspan(8, 1));
  EXPECT_LE(test::compare_rows(again, std::span(want).subspan(8 * nv, nv), 1).max_abs, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Checkpoints, DeepseekGolden, ::testing::Values("tiny-dsvl2-mha", "tiny-dsvl2-mla"),
                         test::name_param);

}  // namespace
}  // namespace navee
