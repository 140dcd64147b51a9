// The trainer's libtorch model and navee's engine are two independent implementations of the embedded
// VLM: on the same weights and the same inputs they must agree within the F32 tolerance of
// ../shared/golden/README.md (max abs <= 0.02, cosine >= 0.99999, argmax equal), for the image rows,
// the full-depth logits and early exits. Built only with -DNAVEE_TRAINER=ON.

#include "export_gguf.hpp"
#include "tiny_vlm.hpp"
#include "training_data.hpp"

#include "demo_generate.hpp"
#include "support/source_tree.hpp"
#include "support/temp_dir.hpp"

#include <navee/ee/crop.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/multimodal.hpp>
#include <navee/model/prompt_template.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace navee {
namespace {

using trainer::TinyVlm;

struct Agreement {
  double max_abs = 0, cosine = 1;
  bool argmax_equal = true;
};

Agreement compare(const std::vector<float>& ours, const torch::Tensor& theirs) {
  const torch::Tensor t = theirs.detach().to(torch::kFloat32).contiguous().view({-1});
  EXPECT_EQ(static_cast<int64_t>(ours.size()), t.numel());
  const float* p = t.data_ptr<float>();
  Agreement a;
  double dot = 0, na = 0, nb = 0;
  size_t best_a = 0, best_b = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    a.max_abs = std::max(a.max_abs, std::abs(double(ours[i]) - p[i]));
    dot += double(ours[i]) * p[i], na += double(ours[i]) * ours[i], nb += double(p[i]) * p[i];
    if (ours[i] > ours[best_a]) best_a = i;
    if (p[i] > p[best_b]) best_b = i;
  }
  a.cosine = dot / std::sqrt(na * nb);
  a.argmax_equal = best_a == best_b;
  return a;
}

void expect_within_f32_tolerance(const Agreement& a, const std::string& what) {
  std::printf("%s: max abs %.3g, cosine %.9f, argmax %s\n", what.c_str(), a.max_abs, a.cosine,
              a.argmax_equal ? "equal" : "DIFFERENT");
  EXPECT_LE(a.max_abs, 0.02) << what;
  EXPECT_GE(a.cosine, 0.99999) << what;
  EXPECT_TRUE(a.argmax_equal) << what;
}

// One generated frame's traffic-light crop through both implementations: rows, then logits at exits.
void check_agreement(TinyVlm& model, const std::filesystem::path& text, const std::filesystem::path& mmproj,
                     const test::TempDir& tmp) {
  torch::NoGradGuard no_grad;
  model->eval();
  const auto tasks = load_tasks(test::source_dir() / "config/tasks/bosch.yaml");
  const Tokenizer tokenizer = trainer::demo_tokenizer(tmp.path() / "scratch");
  const auto prompts = trainer::make_task_prompts(tasks, tokenizer);
  trainer::ExampleStream stream(prompts, 77, static_cast<int>(model->shape.image_size), ImageNormalization{});
  const trainer::Batch b = stream.next(0, 1);

  // navee: the same crop from the same frame, through the exported files.
  const auto frame = demo::generate_frame(77, 0);
  const demo::LabelledRecord* light = nullptr;
  for (const auto& r : frame.records)
    if (r.task == "traffic_light_state" && light == nullptr) light = &r;
  ASSERT_NE(light, nullptr);
  const auto crop = crop_for_task(tasks[0], BoundingBox{double(light->box->x), double(light->box->y),
                                                        double(light->box->width), double(light->box->height)},
                                  frame.image);
  const auto clip = ClipVisionModel::load(mmproj);
  const auto llama = LlamaModel::load(text);
  ThreadPool pool(2);
  const ImageEmbedding emb = embed_image(*clip, crop, LlavaImageOptions{}, pool);  // the file says: pad
  const torch::Tensor rows = model->image_rows(b.pixels);
  expect_within_f32_tolerance(compare(emb.rows, rows), "image rows");

  const auto chunks = tokenize_prompt(tokenizer, apply_prompt_template(PromptTemplate::Vicuna, tasks[0].question, true));
  const ImageEmbedding* images[] = {&emb};
  for (const int exit : {2, 5, static_cast<int>(model->shape.t_layers)}) {
    DecoderSession session(llama);
    EvalRequest request;
    request.exit_layer = exit;
    const std::vector<float> ours = eval_prompt(session, chunks, images, request);
    // libtorch: the prompt without the answer (the suffix's last position predicts the answer).
    const auto suffix = b.suffix.index({torch::indexing::Slice(), torch::indexing::Slice(0, int64_t(prompts[0].suffix.size()))});
    const auto h = model->hidden(b.prefix, rows, suffix, exit);
    const auto theirs = model->logits(h.index({0, -1}));
    expect_within_f32_tolerance(compare(ours, theirs), "logits at exit " + std::to_string(exit));
  }
}

TEST(LibtorchAgreement, FreshWeightsExportedAsF32) {
  test::TempDir tmp;
  torch::manual_seed(5);
  trainer::TinyVlmShape shape;
  shape.n_vocab = trainer::demo_tokenizer(tmp.path() / "vocab").n_vocab();
  TinyVlm model(shape);
  const auto text = tmp / "m.gguf", mmproj = tmp / "p.gguf";
  trainer::write_text_gguf(text, model, DType::F32, {});
  trainer::write_mmproj_gguf(mmproj, model, DType::F32, {});
  check_agreement(model, text, mmproj, tmp);
}

TEST(LibtorchAgreement, ShippedModelFiles) {
  const auto dir = test::source_dir() / "data/models";
  const auto text = dir / "navee-drive-vlm.gguf", mmproj = dir / "navee-drive-vlm-mmproj.gguf";
  if (!std::filesystem::exists(text)) GTEST_SKIP() << "no shipped model at " << text;
  test::TempDir tmp;
  TinyVlm model(trainer::shape_of_gguf(text, mmproj));
  trainer::load_gguf_weights(model, text, mmproj);  // libtorch on exactly the shipped (F16) weights
  check_agreement(model, text, mmproj, tmp);
}

}  // namespace
}  // namespace navee
