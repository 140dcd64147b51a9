// Early-exit semantics on generated models (no ../shared needed): per-call exit, cache depth rules,
// truncate/fork, the all-layers lens and label-restricted heads.

#include "support/compare.hpp"
#include "support/temp_dir.hpp"

#include <navee/core/error.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/random_llama.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace navee {
namespace {

class DecoderExit : public ::testing::Test {
 protected:
  void SetUp() override {
    RandomLlamaSpec spec;
    spec.n_layer = 5;
    spec.type = DType::Q8_0;
    write_random_llama(dir_ / "m.gguf", spec);
    model_ = LlamaModel::load(dir_ / "m.gguf");
  }
  DecoderSession session(int max_depth = 0) {
    SessionOptions o;
    o.n_ctx = 64;
    o.max_depth = max_depth;
    o.n_threads = 2;
    return DecoderSession(model_, o);
  }
  test::TempDir dir_;
  std::shared_ptr<const LlamaModel> model_;
  const std::vector<int32_t> prompt_{1, 17, 300, 42, 999, 5, 77};
};

const test::Tolerance kSame{1e-5, 0.9999999, 1.0};

TEST_F(DecoderExit, PerCallExitEqualsSessionTruncatedToK) {
  for (int k = 1; k <= 5; ++k) {
    auto full = session();
    auto cut = session(k);
    EvalRequest at_k;
    at_k.exit_layer = k;
    at_k.logits = LogitsFor::All;
    EvalRequest all;
    all.logits = LogitsFor::All;
    const auto a = full.eval_tokens(prompt_, at_k);
    const auto b = cut.eval_tokens(prompt_, all);
    test::expect_close(a, b, static_cast<int64_t>(prompt_.size()), kSame, "k=" + std::to_string(k));
    // And every later token: only K blocks ran, so only K are cached and deeper exits are refused.
    EXPECT_EQ(full.cached_depth(), k);
    const int32_t next = 3;
    if (k < 5) {
      EvalRequest deeper;
      deeper.exit_layer = k + 1;
      EXPECT_THROW(full.eval_tokens(std::span<const int32_t>(&next, 1), deeper), Error);
    }
    const auto c = full.eval_tokens(std::span<const int32_t>(&next, 1), at_k);
    const auto d = cut.eval_tokens(std::span<const int32_t>(&next, 1));
    test::expect_close(c, d, 1, kSame, "next token k=" + std::to_string(k));
  }
}

TEST_F(DecoderExit, IncrementalDecodeEqualsOneBatch) {
  auto batch = session();
  EvalRequest all;
  all.logits = LogitsFor::All;
  const auto whole = batch.eval_tokens(prompt_, all);
  auto step = session();
  std::vector<float> pieces;
  for (size_t i = 0; i < prompt_.size(); ++i) {
    const auto l = step.eval_tokens(std::span<const int32_t>(&prompt_[i], 1));
    pieces.insert(pieces.end(), l.begin(), l.end());
  }
  test::expect_close(pieces, whole, static_cast<int64_t>(prompt_.size()), {2e-4, 0.999999, 1.0}, "decode vs prefill");
}

TEST_F(DecoderExit, TruncateForksFromASharedPrefix) {
  auto s = session();
  EvalRequest none;
  none.logits = LogitsFor::None;
  s.eval_tokens(std::span<const int32_t>(prompt_).first(4), none);
  const int64_t prefix = s.n_past();
  const std::vector<int32_t> q1{9, 10}, q2{11, 12, 13};
  EvalRequest at2;
  at2.exit_layer = 2;
  const auto a1 = s.eval_tokens(q1, at2);
  s.truncate(prefix);
  EvalRequest at4;
  at4.exit_layer = 4;
  const auto a2 = s.eval_tokens(q2, at4);  // deeper than the previous question: fine after truncate
  // Reference: fresh sessions running the whole sequences.
  auto r1 = session();
  std::vector<int32_t> s1(prompt_.begin(), prompt_.begin() + 4);
  s1.insert(s1.end(), q1.begin(), q1.end());
  r1.eval_tokens(std::span<const int32_t>(s1).first(4), none);
  test::expect_close(a1, r1.eval_tokens(q1, at2), 1, kSame, "question 1");
  auto r2 = session();
  r2.eval_tokens(std::span<const int32_t>(prompt_).first(4), none);
  test::expect_close(a2, r2.eval_tokens(q2, at4), 1, kSame, "question 2");
  EXPECT_THROW(s.truncate(s.n_past() + 1), Error);
}

TEST_F(DecoderExit, AllLayersLensEqualsHeadOnEveryBlockOutput) {
  auto s = session();
  std::vector<std::vector<float>> last_rows;
  const int64_t n_embd = model_->n_embd();
  const LayerObserver keep = [&](int, std::span<const float> r, int64_t n) {
    last_rows.emplace_back(r.begin() + (n - 1) * n_embd, r.begin() + n * n_embd);
  };
  EvalRequest req;
  req.observer = &keep;
  const auto final_logits = s.eval_tokens(prompt_, req);

  auto p = session();
  const auto layers = p.eval_tokens_all_layers(prompt_);
  const int64_t V = model_->n_vocab();
  ASSERT_EQ(static_cast<int64_t>(layers.size()), 5 * V);
  for (int l = 0; l < 5; ++l) {
    const auto want = s.head(last_rows[static_cast<size_t>(l)], 1);
    test::expect_close(std::span<const float>(layers).subspan(static_cast<size_t>(l * V), static_cast<size_t>(V)),
                       want, 1, kSame, "layer " + std::to_string(l));
  }
  test::expect_close(std::span<const float>(layers).subspan(static_cast<size_t>(4 * V)), final_logits, 1, kSame,
                     "last layer = model output");

  // Label-restricted lens: only the requested rows of the head, same values.
  const std::vector<int32_t> labels{5, 900, 17, 1023};
  auto q = session();
  const auto sub = q.eval_tokens_all_layers(prompt_, labels);
  ASSERT_EQ(sub.size(), 5 * labels.size());
  for (int l = 0; l < 5; ++l)
    for (size_t j = 0; j < labels.size(); ++j)
      EXPECT_NEAR(sub[static_cast<size_t>(l) * labels.size() + j],
                  layers[static_cast<size_t>(l * V + labels[j])], 1e-4)
          << "layer " << l << " label " << labels[j];
}

TEST_F(DecoderExit, EmbeddingRowsEqualTokenLookups) {
  auto a = session();
  EvalRequest all;
  all.logits = LogitsFor::All;
  const auto by_id = a.eval_tokens(prompt_, all);
  std::vector<float> rows(prompt_.size() * static_cast<size_t>(model_->n_embd()));
  for (size_t i = 0; i < prompt_.size(); ++i)
    weight_row(model_->token_embd(), prompt_[i], rows.data() + i * static_cast<size_t>(model_->n_embd()));
  auto b = session();
  const auto by_row = b.eval_embeddings(rows, static_cast<int64_t>(prompt_.size()), all);
  test::expect_close(by_row, by_id, static_cast<int64_t>(prompt_.size()), kSame, "embeddings vs ids");
}

TEST_F(DecoderExit, BadRequestsGetClearErrors) {
  auto s = session(3);
  EvalRequest r;
  r.exit_layer = 4;
  EXPECT_THROW(s.eval_tokens(prompt_, r), Error);
  const std::vector<int32_t> bad{1, 5000};
  EXPECT_THROW(s.eval_tokens(bad), Error);
  EXPECT_THROW(s.eval_tokens({}), Error);
  try {
    std::vector<int32_t> long_prompt(65, 1);
    s.eval_tokens(long_prompt);
    FAIL() << "context overflow accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("n_ctx 64"), std::string::npos) << e.what();
  }
  SessionOptions o;
  o.max_depth = 6;
  EXPECT_THROW(DecoderSession(model_, o), Error);
}

TEST(DecoderModel, TiedHeadUsesTokenEmbeddings) {
  test::TempDir dir;
  RandomLlamaSpec spec;
  spec.n_layer = 2;
  spec.tied_output = true;
  write_random_llama(dir / "tied.gguf", spec);
  auto m = LlamaModel::load(dir / "tied.gguf");
  EXPECT_TRUE(m->tied_output());
  EXPECT_EQ(m->output().data, m->token_embd().data);
  DecoderSession s(m);
  const std::vector<int32_t> p{1, 2, 3};
  EXPECT_EQ(s.eval_tokens(p).size(), static_cast<size_t>(m->n_vocab()));
}

}  // namespace
}  // namespace navee
