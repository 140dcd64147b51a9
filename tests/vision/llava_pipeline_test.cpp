// The whole LLaVA image path against ../shared/golden: packed LLaVA-1.6 rows (golden/anyres/*/packed.f32),
// the LLaVA-1.5 tile (golden/clip), and the language model over prefix + image + suffix.

#include "support/compare.hpp"
#include "support/layer_capture.hpp"
#include "support/shared_data.hpp"

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/model/multimodal.hpp>

#include <gtest/gtest.h>

#include <string>

namespace navee {
namespace {

using test::read_f32_file;
using test::read_ids_file;
using test::shared_path;

const test::Tolerance kF16{0.02, 0.99999, 1.0};

std::shared_ptr<const ClipVisionModel> clip(const std::string& name) {
  return ClipVisionModel::load(shared_path("fixtures/models/" + name));
}

class AnyresPipeline : public ::testing::TestWithParam<std::string> {};

TEST_P(AnyresPipeline, PackedRowsAndSuffixLogitsMatchTheReference) {
  const std::string image = GetParam();
  const std::string file = image == "portrait450x1000" ? image + ".jpg" : image + ".png";
  NAVEE_REQUIRE_SHARED("golden/anyres/" + image);
  NAVEE_REQUIRE_SHARED("fixtures/images/" + file);
  const auto dir = shared_path("golden/anyres/" + image);
  const auto mmproj = clip("tiny-llava16-mmproj-f16.gguf");
  ThreadPool pool(2);
  const ImageEmbedding e = embed_image(*mmproj, decode_image_file(shared_path("fixtures/images/" + file)), {}, pool);
  ASSERT_TRUE(e.geometry.has_value());
  const auto want = read_f32_file(dir / "packed.f32");
  ASSERT_EQ(e.rows.size(), want.size()) << "n_tokens " << e.n_rows;
  test::expect_close(e.rows, want, e.n_rows, {0.02, 0.99999, 0.0}, image + " packed rows");

  // Prefix + image rows + suffix through the text model: logits and residuals at the suffix positions.
  auto model = LlamaModel::load(shared_path("fixtures/models/tiny-llava-text-f16.gguf"));
  check_vision_fits_text(*mmproj, *model);
  const auto prefix = read_ids_file(shared_path("golden/anyres/prefix_tokens.txt"));
  const auto suffix = read_ids_file(shared_path("golden/anyres/suffix_tokens.txt"));
  const auto n = static_cast<int64_t>(suffix.size());
  const auto want_logits = read_f32_file(dir / "suffix_logits.f32");
  SessionOptions o;
  o.n_ctx = static_cast<int64_t>(prefix.size() + suffix.size()) + e.n_rows;
  o.n_threads = 2;
  EvalRequest quiet;
  quiet.logits = LogitsFor::None;
  using Run = test::CapturedRun;
  auto run = [&](const SessionOptions& opt, int exit_layer) {
    DecoderSession s(model, opt);
    s.eval_tokens(prefix, quiet);
    s.eval_embeddings(e.rows, e.n_rows, quiet);
    return test::eval_capturing_layers(s, suffix, exit_layer);
  };

  // Exact numerics (f32 attention): over these ~2000-position sequences the suffix logits sit 0.10-0.57
  // max abs from the reference (cosine >= 0.998; measured 0.569 square672, 0.378 road1280x720, 0.298
  // portrait450x1000, 0.100 tile336), because llama.cpp sums attention's V in an f16 buffer for
  // short ubatches (docs/numerics.md). The bound below is that measured regression bound.
  {
    const test::Tolerance kMeasured{0.6, 0.998, 0.8};
    const Run r = run(o, 0);
    const auto c = test::expect_close(r.logits, want_logits, n, kMeasured, image + " exact suffix logits");
    std::printf("[ info ] %s suffix logits vs reference, exact numerics: %s\n", image.c_str(), test::describe(c).c_str());
  }

  // llama.cpp numerics reproduce the reference within golden/README's F16 tolerance. Measured max abs
  // with our packed rows: 0.0136 square672, 0.0118 road1280x720, 0.0114 portrait450x1000, 0.0134
  // tile336 (with the reference's own packed.f32 rows: 0.0085 / 0.0066 / 0.0072 / 0.0076), cosine
  // >= 0.999999, every argmax (docs/numerics.md).
  SessionOptions ol = o;
  ol.numerics = Numerics::LlamaCpp;
  const Run full = run(ol, 0);
  const auto c = test::expect_close(full.logits, want_logits, n, kF16, image + " llama.cpp-numerics suffix logits");
  std::printf("[ info ] %s suffix logits vs reference, llama.cpp numerics: %s\n", image.c_str(), test::describe(c).c_str());
  ASSERT_EQ(static_cast<int>(full.l_out.size()), model->n_layer());
  for (int l = 0; l < model->n_layer(); ++l) {
    const auto want_l = read_f32_file(dir / ("suffix_l_out_" + std::to_string(l) + ".f32"));
    const auto cl = test::compare_rows(full.l_out[static_cast<size_t>(l)], want_l, n);
    EXPECT_GE(cl.min_cosine, 0.99999) << image << " layer " << l << ": " << test::describe(cl);
  }

  // Early exit over the whole sequence (image rows included) equals the lens on suffix_l_out_{K-1}.
  for (int k : {2, 5}) {
    SessionOptions ok = ol;
    ok.max_depth = k;
    const Run exit = run(ok, 0);
    DecoderSession lens_session(model, ok);
    // Exact: the lens on our own full-depth residual after K blocks.
    const auto lens = lens_session.head(full.l_out[static_cast<size_t>(k - 1)], n);
    test::expect_close(exit.logits, lens, n, {1e-4, 0.9999999, 1.0}, image + " exit " + std::to_string(k) + " vs lens");
    // And the reference's residual through our head.
    const auto ref_lens = lens_session.head(read_f32_file(dir / ("suffix_l_out_" + std::to_string(k - 1) + ".f32")), n);
    test::expect_close(exit.logits, ref_lens, n, kF16, image + " exit " + std::to_string(k) + " vs reference lens");
  }
}

INSTANTIATE_TEST_SUITE_P(Golden, AnyresPipeline,
                         ::testing::Values("square672", "road1280x720", "portrait450x1000", "tile336"));

TEST(Llava15Pipeline, TileAndWholePromptMatchTheReference) {
  NAVEE_REQUIRE_SHARED("golden/clip/llava15-nofl-tile336");
  const auto dir = shared_path("golden/clip/llava15-nofl-tile336");
  const auto mmproj = clip("tiny-llava15-mmproj-nofl-f16.gguf");
  ThreadPool pool(2);
  const ImageEmbedding e = embed_image(*mmproj, decode_image_file(shared_path("fixtures/images/tile336.png")), {}, pool);
  EXPECT_FALSE(e.geometry.has_value());
  ASSERT_EQ(e.n_rows, 576);
  test::expect_close(e.rows, read_f32_file(dir / "image_embd.f32"), 576, {0.02, 0.99999, 0.0}, "llava15 tile");

  auto model = LlamaModel::load(shared_path("fixtures/models/tiny-llava-text-f16.gguf"));
  const Tokenizer tok = Tokenizer::from_gguf(model->file());
  const auto chunks = tokenize_prompt(
      tok,
      "A chat between a curious human and an artificial intelligence assistant. USER: <image>\nWhat color is the "
      "traffic light? ASSISTANT:");
  SessionOptions o;
  o.n_ctx = 700;
  o.n_threads = 2;
  const ImageEmbedding* images[] = {&e};
  const auto want = read_f32_file(dir / "logits_last.f32");
  {
    DecoderSession s(model, o);
    // 594 positions: the long-context gap of the anyres test, smaller (measured 0.029 max abs).
    test::expect_close(eval_prompt(s, chunks, images), want, 1, {0.05, 0.99999, 1.0}, "llava15 last logits");
  }
  o.numerics = Numerics::LlamaCpp;
  DecoderSession s(model, o);
  const auto c = test::expect_close(eval_prompt(s, chunks, images), want, 1, kF16, "llava15 last logits, llama.cpp numerics");
  std::printf("[ info ] llava15 last logits, llama.cpp numerics: %s\n", test::describe(c).c_str());
}

TEST(LlavaPipeline, MismatchedTextModelIsRefusedWithBothWidths) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-f32.gguf");
  const auto mmproj = clip("tiny-llava16-mmproj-f16.gguf");
  auto model = LlamaModel::load(shared_path("fixtures/models/tiny-llama-f32.gguf"));
  try {
    check_vision_fits_text(*mmproj, *model);
    FAIL() << "accepted an mmproj of width 128 for a 256-wide model";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("128"), std::string::npos) << m;
    EXPECT_NE(m.find("256"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace navee
