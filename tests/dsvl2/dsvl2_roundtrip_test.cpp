// What `navee convert` writes from the fixture folders, through the decoder, against
// ../shared/golden/deepseek_vl2 for both checkpoints. An F32 conversion must give the reference's numbers
// within golden/README's tolerances (0.02, cosine 0.99999, every argmax): the text prompt, the exit at
// K=2, and the three image prompts with the golden image rows. The converter's default BF16 file rounds
// activations to bf16 before each product, as llama.cpp does for BF16 weights (docs/numerics.md), and is
// held to golden/README's BF16 bounds.

#include "support/compare.hpp"
#include "support/dsvl2_converted.hpp"
#include "support/dsvl2_prompt.hpp"
#include "support/param_names.hpp"
#include "support/shared_data.hpp"

#include <navee/io/image_decode.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/llava_image.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace navee {
namespace {

using test::read_f32_file;
using test::shared_path;

class Dsvl2Roundtrip : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED("golden/deepseek_vl2/" + GetParam() + "/text/logits.f32");
    NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/" + GetParam() + "/model.safetensors");
    use(DType::F32);
  }
  void use(DType type) {
    const auto& files = test::dsvl2_converted(GetParam(), type, type == DType::F32 ? DType::F32 : DType::F16);
    model_ = LlamaModel::load(files.text);
    clip_ = ClipVisionModel::load(files.mmproj);
  }
  std::filesystem::path golden(const std::string& c) const {
    return shared_path("golden/deepseek_vl2/" + GetParam() + "/" + c);
  }

  // The case's logits at every position; its image's rows are the golden ones, or navee's own from the
  // fixture image.
  std::vector<float> run_case(const std::string& c, int exit_layer, bool own_rows) {
    const auto prompt = test::dsvl2_prompt(golden(c));
    std::vector<float> rows;
    if (!prompt.image_case.empty() && !own_rows) {
      rows = read_f32_file(golden(prompt.image_case) / "image_rows.f32");
    } else if (!prompt.image_case.empty()) {
      std::ifstream in(shared_path("golden/deepseek_vl2/images/" + prompt.image_case + "/meta.json"));
      const auto image = nlohmann::json::parse(in).at("image").get<std::string>();
      rows = embed_image(*clip_, decode_image_file(shared_path("fixtures/images/" + image)), {}, pool_).rows;
    }
    SessionOptions o;
    o.n_ctx = 2048;
    o.n_threads = 2;
    DecoderSession s(model_, o);
    EvalRequest req;
    req.exit_layer = exit_layer;
    req.logits = LogitsFor::All;
    return test::eval_dsvl2_prompt(s, prompt, rows, req);
  }

  void expect_case(const std::string& c, int exit_layer = 0, bool own_rows = false, test::Tolerance tol = {}) {
    const auto got = run_case(c, exit_layer, own_rows);
    const auto want = read_f32_file(golden(c) / "logits.f32");
    const auto rows = static_cast<int64_t>(want.size()) / model_->n_vocab();
    const auto cmp = test::expect_close(got, want, rows, tol, GetParam() + " " + c + " logits");
    std::printf("[ info ] %s %s: %s\n", GetParam().c_str(), c.c_str(), test::describe(cmp).c_str());
  }

  std::shared_ptr<const LlamaModel> model_;
  std::shared_ptr<const ClipVisionModel> clip_;
  ThreadPool pool_{2};
};

TEST_P(Dsvl2Roundtrip, TextPromptAndExitAtTwo) {
  EXPECT_EQ(model_->hparams().architecture, GetParam().ends_with("mla") ? "deepseek2" : "deepseek");
  expect_case("text");
  expect_case("exit_k2_text", 2);
  expect_case("exit_k2_tile336", 2);
}

TEST_P(Dsvl2Roundtrip, ImagePromptsWithTheGoldenImageRows) {
  for (const std::string c : {"tile336", "portrait450x1000", "road1280x720"}) expect_case(c);
}

TEST_P(Dsvl2Roundtrip, DefaultBf16FileWithinTheBf16Bounds) {
  use(DType::BF16);
  // golden/README's BF16 row (0.1, cosine 0.9999). Its "every argmax" is relaxed to 80%: the MLA text prompt
  // has reference top-two gaps of 0.0016 and 0.0018 (positions 11 and 13), which bf16 rounding (logits
  // move by up to 0.06) may flip.
  expect_case("text", 0, false, {0.1, 0.9999, 0.8});
  expect_case("exit_k2_text", 2, false, {0.1, 0.9999, 0.8});
}

// DISABLED: the golden image prompts' logits were computed from image rows made with 0.5 x (1 + erf(x)) in
// the projector instead of the reference's GELU (Dsvl2VisionGolden.GoldenRowsUseErfOfXInTheProjector
// proves it and fails once the golden data is regenerated); navee's rows follow the reference, so these
// logits cannot match until then. The golden rows through the decoder are checked above.
TEST_P(Dsvl2Roundtrip, DISABLED_ImagePromptsWithNaveesOwnImageRows) {
  for (const std::string c : {"tile336", "portrait450x1000", "road1280x720"}) expect_case(c, 0, true);
}

INSTANTIATE_TEST_SUITE_P(Checkpoints, Dsvl2Roundtrip, ::testing::Values("tiny-dsvl2-mha", "tiny-dsvl2-mla"),
                         test::name_param);

}  // namespace
}  // namespace navee
