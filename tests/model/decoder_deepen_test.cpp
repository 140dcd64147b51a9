// DecoderSession::deepen: an evaluation continued deeper from kept residuals equals one run that deep from
// the start, bit for bit (the same blocks on the same inputs), and refuses what the cache cannot serve.

#include "support/temp_dir.hpp"

#include <navee/core/error.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/random_llama.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace navee {
namespace {

class DecoderDeepen : public ::testing::Test {
 protected:
  void SetUp() override {
    RandomLlamaSpec spec;
    spec.n_layer = 6;
    spec.type = DType::Q8_0;
    write_random_llama(dir_ / "m.gguf", spec);
    model_ = LlamaModel::load(dir_ / "m.gguf");
  }
  DecoderSession session(int threads = 2) {
    SessionOptions o;
    o.n_ctx = 64;
    o.n_threads = threads;
    return DecoderSession(model_, o);
  }
  static EvalRequest at(int exit, std::vector<float>* residual, LogitsFor logits = LogitsFor::None) {
    EvalRequest r;
    r.exit_layer = exit;
    r.logits = logits;
    r.residual_out = residual;
    return r;
  }
  test::TempDir dir_;
  std::shared_ptr<const LlamaModel> model_;
  const std::vector<int32_t> prefix_{1, 17, 300, 42, 999};
  const std::vector<int32_t> question_{5, 77, 8};
};

TEST_F(DecoderDeepen, ContinuingDeeperEqualsRunningThatDeepFromTheStart) {
  for (int shallow = 1; shallow < 6; ++shallow) {
    for (int deep = shallow + 1; deep <= 6; ++deep) {
      // Reference: both segments straight to `deep`.
      auto ref = session();
      ref.eval_tokens(prefix_, at(deep, nullptr));
      const auto want = ref.eval_tokens(question_, at(deep, nullptr, LogitsFor::All));

      // Both segments only to `shallow`, then deepened in position order.
      auto s = session();
      std::vector<float> prefix_res, question_res;
      s.eval_tokens(prefix_, at(shallow, &prefix_res));
      s.eval_tokens(question_, at(shallow, &question_res));
      EXPECT_EQ(s.cached_depth(), shallow);
      s.deepen(0, prefix_res, static_cast<int64_t>(prefix_.size()), shallow, deep, at(0, nullptr));
      const auto got = s.deepen(static_cast<int64_t>(prefix_.size()), question_res,
                                static_cast<int64_t>(question_.size()), shallow, deep, at(0, nullptr, LogitsFor::All));
      ASSERT_EQ(got.size(), want.size());
      EXPECT_EQ(got, want) << "shallow " << shallow << " deep " << deep;
      EXPECT_EQ(s.cached_depth(), deep);
      // And the session goes on from there like the reference.
      const int32_t next = 11;
      EXPECT_EQ(s.eval_tokens(std::span<const int32_t>(&next, 1), at(deep, nullptr, LogitsFor::Last)),
                ref.eval_tokens(std::span<const int32_t>(&next, 1), at(deep, nullptr, LogitsFor::Last)));
    }
  }
}

TEST_F(DecoderDeepen, ResidualOutIsTheLensInput) {
  auto s = session();
  std::vector<float> residual;
  const auto logits = s.eval_tokens(prefix_, at(3, &residual, LogitsFor::Last));
  ASSERT_EQ(residual.size(), prefix_.size() * static_cast<size_t>(model_->n_embd()));
  const auto last = std::span<const float>(residual).subspan((prefix_.size() - 1) * static_cast<size_t>(model_->n_embd()));
  EXPECT_EQ(s.head(last, 1), logits);
}

TEST_F(DecoderDeepen, RefusesWhatTheCacheCannotServe) {
  auto s = session();
  std::vector<float> prefix_res, question_res;
  s.eval_tokens(prefix_, at(2, &prefix_res));
  s.eval_tokens(question_, at(2, &question_res));
  const auto n_q = static_cast<int64_t>(question_.size());
  // The question's positions cannot go deeper than the prefix before them.
  try {
    s.deepen(static_cast<int64_t>(prefix_.size()), question_res, n_q, 2, 4);
    FAIL() << "deepened past the prefix's cache";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("deepen the earlier positions first"), std::string::npos) << e.what();
  }
  EXPECT_THROW(s.deepen(0, prefix_res, static_cast<int64_t>(prefix_.size()), 2, 2), Error);   // nothing to do
  EXPECT_THROW(s.deepen(0, prefix_res, static_cast<int64_t>(prefix_.size()), 2, 7), Error);   // beyond max_depth
  EXPECT_THROW(s.deepen(6, question_res, n_q, 2, 3), Error);                                  // not cached
  EXPECT_THROW(s.deepen(0, question_res, static_cast<int64_t>(prefix_.size()), 2, 3), Error); // wrong row count
}

TEST_F(DecoderDeepen, ThreadCountChangesNoBit) {
  std::vector<std::vector<float>> outs;
  for (int threads : {1, 2, 3}) {
    auto s = session(threads);
    std::vector<float> prefix_res;
    s.eval_tokens(prefix_, at(2, &prefix_res));
    s.deepen(0, prefix_res, static_cast<int64_t>(prefix_.size()), 2, 5);
    outs.push_back(s.eval_tokens(question_, at(5, nullptr, LogitsFor::All)));
  }
  EXPECT_EQ(outs[0], outs[1]);
  EXPECT_EQ(outs[0], outs[2]);
}

}  // namespace
}  // namespace navee
