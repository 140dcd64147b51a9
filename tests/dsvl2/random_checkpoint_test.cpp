// Random DeepSeek-VL2 folders (what the benches convert at the real Tiny/Small shapes) at the fixtures'
// shape: the folder converts with navee convert into files every model command reads (MHA and MLA), its
// tokenizer tokenises prompts with the real special tokens, images take the real token counts, the
// parameter count is the file's, and the bytes depend on the seed only.

#include "support/temp_dir.hpp"

#include <navee/core/error.hpp>
#include <navee/core/file_io.hpp>
#include <navee/hf/convert.hpp>
#include <navee/hf/random_checkpoint.hpp>
#include <navee/hf/safetensors.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/tokenizer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace navee::hf {
namespace {

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void expect_converted_model_runs(const RandomDsvl2Spec& spec, const std::string& arch) {
  test::TempDir dir;
  write_random_dsvl2_folder(dir / "hf", spec);
  const auto st = SafetensorsModel::open(dir / "hf");
  int64_t n = 0;
  for (const StTensor* t : st.tensors()) n += t->n_elements();
  EXPECT_EQ(n, random_dsvl2_parameters(spec));

  ConvertOptions o;
  o.hf_dir = dir / "hf";
  o.text_out = dir / "m.gguf";
  o.mmproj_out = dir / "p.gguf";
  EXPECT_EQ(convert_deepseek_vl2(o).arch, arch);
  const auto model = LlamaModel::load(o.text_out);
  EXPECT_EQ(model->n_layer(), spec.num_hidden_layers);
  EXPECT_EQ(model->n_vocab(), spec.vocab_size);

  const Tokenizer tok = Tokenizer::from_gguf(model->file());
  const auto ids = tok.encode("<|User|>: Is there a car?\n\n<|Assistant|>:");
  ASSERT_GE(ids.size(), 4u);
  EXPECT_EQ(ids[0], 0);    // BOS
  EXPECT_EQ(ids[1], 265);  // <|User|>, matched whole
  EXPECT_EQ(ids[ids.size() - 2], 266);  // <|Assistant|>, then the byte token of ":"

  SessionOptions so;
  so.n_ctx = 1200;
  so.n_threads = 2;
  DecoderSession s(model, so);
  const auto logits = s.eval_tokens(ids);
  ASSERT_EQ(static_cast<int64_t>(logits.size()), spec.vocab_size);
  for (const float v : logits) ASSERT_TRUE(std::isfinite(v));

  const auto clip = ClipVisionModel::load(o.mmproj_out);
  ThreadPool pool(2);
  ImageRGB8 image(640, 480);
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<uint8_t>(i * 7);
  const ImageEmbedding e = embed_image(*clip, image, {}, pool);
  EXPECT_EQ(e.n_rows, 1023);  // 640x480 -> the 768x768 canvas (golden/deepseek_vl2/checks.json)
  EXPECT_EQ(e.n_embd, spec.hidden_size);
  const auto after = s.eval_embeddings(e.rows, e.n_rows);
  for (const float v : after) ASSERT_TRUE(std::isfinite(v));
}

TEST(RandomDsvl2, MhaFolderConvertsAndRuns) { expect_converted_model_runs(random_dsvl2_preset("tiny"), "deepseek"); }

TEST(RandomDsvl2, MlaFolderConvertsAndRuns) {
  RandomDsvl2Spec s = random_dsvl2_preset("tiny");
  s.use_mla = true;
  expect_converted_model_runs(s, "deepseek2");
}

TEST(RandomDsvl2, TheSeedDecidesTheBytes) {
  test::TempDir dir;
  RandomDsvl2Spec s = random_dsvl2_preset("tiny");
  s.num_hidden_layers = 2;
  write_random_dsvl2_folder(dir / "a", s);
  write_random_dsvl2_folder(dir / "b", s);
  s.seed += 1;
  write_random_dsvl2_folder(dir / "c", s);
  const auto a = file_bytes(dir / "a" / "model.safetensors");
  EXPECT_EQ(a, file_bytes(dir / "b" / "model.safetensors"));
  EXPECT_NE(a, file_bytes(dir / "c" / "model.safetensors"));
  EXPECT_FALSE(std::filesystem::exists(dir / "a" / "model.safetensors.tmp"));
}

TEST(RandomDsvl2, RealShapesAndBadSpecs) {
  // deepseek-vl2-tiny: 3.37 B parameters in all (DeepSeek's figure, without the unused MAP head).
  const double tiny = static_cast<double>(random_dsvl2_parameters(random_dsvl2_preset("vl2-tiny")));
  EXPECT_NEAR(tiny / 1e9, 3.37, 0.05);
  // deepseek-vl2-small: 16.1 B.
  EXPECT_NEAR(static_cast<double>(random_dsvl2_parameters(random_dsvl2_preset("vl2-small"))) / 1e9, 16.1, 0.3);
  EXPECT_THROW(random_dsvl2_preset("vl2-large"), Error);
  test::TempDir dir;
  RandomDsvl2Spec s = random_dsvl2_preset("tiny");
  s.num_attention_heads = 3;
  EXPECT_THROW(write_random_dsvl2_folder(dir / "x", s), Error);
}

}  // namespace
}  // namespace navee::hf
