// Label scoring: answer forms tokenized as the prompt's continuation on the real LLaMA-2 vocabulary, the
// distinct-first-token refusal, label probabilities against hand-computed softmaxes, generate-mode string
// matching and the argmax.

#include <navee/core/error.hpp>
#include <navee/ee/task.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/tokenizer.hpp>

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using navee::LabelForms;
using navee::ScoringMode;
using navee::TaskDefinition;
using navee::Tokenizer;

using navee::test::kTextModel;

Tokenizer llama2_tokenizer() {
  const auto file = navee::gguf::Reader::open(navee::test::shared_path(kTextModel));
  return Tokenizer::from_gguf(*file);
}

TaskDefinition make_task(std::vector<navee::TaskLabel> labels, ScoringMode scoring = ScoringMode::FirstToken) {
  TaskDefinition t;
  t.id = "test_task";
  t.question = "?";
  t.labels = std::move(labels);
  t.scoring = scoring;
  t.source = "tasks.yaml:7";
  return t;
}

std::vector<std::string> pieces(const Tokenizer& tok, const std::vector<int32_t>& ids) {
  std::vector<std::string> out;
  for (const int32_t id : ids) out.push_back(tok.piece(id));
  return out;
}

// ---- scoring mode names ----------------------------------------------------------------------------

TEST(ScoringModeNames, RoundTripAndRejectOthers) {
  for (const ScoringMode m : {ScoringMode::FirstToken, ScoringMode::Sequence, ScoringMode::Generate})
    EXPECT_EQ(navee::scoring_mode_from_name(navee::scoring_mode_name(m)), m);
  EXPECT_EQ(navee::scoring_mode_name(ScoringMode::FirstToken), "first-token");
  EXPECT_EQ(navee::scoring_mode_name(ScoringMode::Sequence), "sequence");
  EXPECT_EQ(navee::scoring_mode_name(ScoringMode::Generate), "generate");
  EXPECT_FALSE(navee::scoring_mode_from_name("first_token"));
  EXPECT_FALSE(navee::scoring_mode_from_name("Sequence"));
  EXPECT_FALSE(navee::scoring_mode_from_name(""));
}

// ---- tokenization of the forms (real vocabulary) ---------------------------------------------------

TEST(TokenizeLabels, AnswersGetTheLeadingSpacePieceAndNoBos) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  const auto task = make_task({{"red", {"Red", "red"}}, {"yellow", {"Yellow"}}, {"green", {"Green"}}});
  const LabelForms forms = navee::tokenize_labels(task, tok);
  EXPECT_EQ(forms.n_labels, 3);
  ASSERT_EQ(forms.tokens.size(), 4u);
  EXPECT_EQ(forms.label, (std::vector<int>{0, 0, 1, 2}));
  EXPECT_EQ(pieces(tok, forms.tokens[0]), (std::vector<std::string>{"\u2581Red"}));
  EXPECT_EQ(pieces(tok, forms.tokens[1]), (std::vector<std::string>{"\u2581red"}));
  EXPECT_EQ(pieces(tok, forms.tokens[2]), (std::vector<std::string>{"\u2581Y", "ellow"}));  // two pieces
  EXPECT_EQ(pieces(tok, forms.tokens[3]), (std::vector<std::string>{"\u2581Green"}));
  ASSERT_EQ(forms.first_tokens.size(), 4u);
  for (size_t f = 0; f < forms.tokens.size(); ++f) {
    EXPECT_EQ(forms.first_tokens[f], forms.tokens[f][0]);
    EXPECT_NE(forms.tokens[f][0], tok.bos_id());
  }
}

TEST(TokenizeLabels, YesAndNoAreTheWellKnownLlama2Pieces) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  const LabelForms forms = navee::tokenize_labels(make_task({{"yes", {"Yes"}}, {"no", {"No"}}}), tok);
  // LLaMA-2's ids for "▁Yes" and "▁No", the tokens an assistant's answer starts with.
  EXPECT_EQ(forms.first_tokens, (std::vector<int32_t>{3869, 1939}));
}

TEST(TokenizeLabels, SharedFirstTokenAcrossLabelsIsRefusedWithAClearMessage) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  // "Car" and "Carriage" both start with the piece "▁Car".
  const auto task = make_task({{"car", {"Car"}}, {"carriage", {"Carriage"}}});
  try {
    navee::tokenize_labels(task, tok);
    FAIL() << "expected an error";
  } catch (const navee::Error& e) {
    const std::string m = e.what();
    for (const std::string fragment : {"tasks.yaml:7", "test_task", "'car'", "'carriage'", "'\u2581Car'",
                                       "scoring: sequence", "scoring: generate"})
      EXPECT_NE(m.find(fragment), std::string::npos) << "expected '" << fragment << "' in: " << m;
  }
}

TEST(TokenizeLabels, SequenceAndGenerateAcceptASharedFirstToken) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  for (const ScoringMode mode : {ScoringMode::Sequence, ScoringMode::Generate}) {
    const auto forms = navee::tokenize_labels(make_task({{"car", {"Car"}}, {"carriage", {"Carriage"}}}, mode), tok);
    ASSERT_EQ(forms.tokens.size(), 2u);
    EXPECT_EQ(forms.first_tokens[0], forms.first_tokens[1]);
    EXPECT_EQ(pieces(tok, forms.tokens[1]), (std::vector<std::string>{"\u2581Car", "riage"}));
  }
}

TEST(TokenizeLabels, FormsOfOneLabelSharingAFirstTokenAreScoredOnce) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  // "Reddish" starts with "▁Red" too: in first-token mode it is the same score as "Red".
  const auto task = make_task({{"red", {"Red", "Reddish", "red"}}, {"green", {"Green"}}});
  const LabelForms first = navee::tokenize_labels(task, tok);
  EXPECT_EQ(first.label, (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(pieces(tok, first.tokens[0]), (std::vector<std::string>{"\u2581Red"}));
  EXPECT_EQ(pieces(tok, first.tokens[1]), (std::vector<std::string>{"\u2581red"}));
  // Sequence mode scores whole answers, so both stay.
  auto seq_task = task;
  seq_task.scoring = ScoringMode::Sequence;
  EXPECT_EQ(navee::tokenize_labels(seq_task, tok).label, (std::vector<int>{0, 0, 0, 1}));
}

// ---- probabilities (hand-computed) -------------------------------------------------------------------

LabelForms forms_with_labels(std::vector<int> labels, int n_labels) {
  LabelForms f;
  f.label = std::move(labels);
  f.n_labels = n_labels;
  for (size_t i = 0; i < f.label.size(); ++i) {
    f.tokens.push_back({static_cast<int32_t>(100 + i)});
    f.first_tokens.push_back(static_cast<int32_t>(100 + i));
  }
  return f;
}

TEST(LabelProbabilities, SoftmaxOverFormsSummedPerLabel) {
  // Forms of labels {0, 1, 1} with scores ln 2, ln 1, ln 5: weights 2, 1, 5 of 8.
  const auto forms = forms_with_labels({0, 1, 1}, 2);
  const std::vector<float> scores{std::log(2.0f), 0.0f, std::log(5.0f)};
  const auto p = navee::label_probabilities(forms, scores);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0], 0.25f, 1e-6f);
  EXPECT_NEAR(p[1], 0.75f, 1e-6f);
}

TEST(LabelProbabilities, LargeScoresDoNotOverflow) {
  // The same weights 2 : 1 : 5, shifted far beyond exp()'s float range either way.
  const auto forms = forms_with_labels({0, 1, 1}, 2);
  for (const float shift : {1000.0f, -1000.0f}) {
    const std::vector<float> scores{shift + std::log(2.0f), shift, shift + std::log(5.0f)};
    const auto p = navee::label_probabilities(forms, scores);
    EXPECT_NEAR(p[0], 0.25f, 1e-5f) << "shift " << shift;
    EXPECT_NEAR(p[1], 0.75f, 1e-5f) << "shift " << shift;
  }
}

TEST(LabelProbabilities, ThreeLabelsOneFormEach) {
  // Scores 0, 1, 2: e^0, e^1, e^2 over their sum.
  const auto forms = forms_with_labels({0, 1, 2}, 3);
  const auto p = navee::label_probabilities(forms, std::vector<float>{0.0f, 1.0f, 2.0f});
  const double total = 1.0 + std::exp(1.0) + std::exp(2.0);
  EXPECT_NEAR(p[0], 1.0 / total, 1e-6);
  EXPECT_NEAR(p[1], std::exp(1.0) / total, 1e-6);
  EXPECT_NEAR(p[2], std::exp(2.0) / total, 1e-6);
  EXPECT_NEAR(p[0] + p[1] + p[2], 1.0f, 1e-6f);
}

TEST(LabelProbabilities, InfiniteScoresAreLimits) {
  const auto forms = forms_with_labels({0, 1, 1}, 2);
  const float inf = std::numeric_limits<float>::infinity();
  // Nothing scored at all (log-probabilities of -inf): the mass is shared by the forms evenly.
  auto p = navee::label_probabilities(forms, std::vector<float>{-inf, -inf, -inf});
  EXPECT_NEAR(p[0], 1.0f / 3.0f, 1e-6f);
  EXPECT_NEAR(p[1], 2.0f / 3.0f, 1e-6f);
  // One form impossible: the others share as usual.
  p = navee::label_probabilities(forms, std::vector<float>{-inf, 0.0f, 0.0f});
  EXPECT_EQ(p[0], 0.0f);
  EXPECT_NEAR(p[1], 1.0f, 1e-6f);
  // +inf takes everything.
  p = navee::label_probabilities(forms, std::vector<float>{inf, 3.0f, 4.0f});
  EXPECT_EQ(p[0], 1.0f);
  EXPECT_EQ(p[1], 0.0f);
}

TEST(LabelProbabilities, BadInputsThrow) {
  const auto forms = forms_with_labels({0, 1}, 2);
  EXPECT_THROW(navee::label_probabilities(forms, std::vector<float>{1.0f}), navee::Error);
  EXPECT_THROW(navee::label_probabilities(forms, std::vector<float>{1.0f, std::nanf("")}), navee::Error);
  auto broken = forms;
  broken.label[1] = 2;  // beyond n_labels
  EXPECT_THROW(navee::label_probabilities(broken, std::vector<float>{1.0f, 2.0f}), navee::Error);
}

// ---- generate-mode matching --------------------------------------------------------------------------

TEST(MatchGeneratedAnswer, CaseInsensitivePrefixAfterSpacesAndPunctuation) {
  const auto task = make_task({{"yes", {"Yes"}}, {"no", {"No"}}}, ScoringMode::Generate);
  EXPECT_EQ(navee::match_generated_answer(task, "Yes"), 0);
  EXPECT_EQ(navee::match_generated_answer(task, "yes, there is a pedestrian."), 0);
  EXPECT_EQ(navee::match_generated_answer(task, "  \"NO\"."), 1);
  EXPECT_EQ(navee::match_generated_answer(task, "\n- no"), 1);
  EXPECT_EQ(navee::match_generated_answer(task, "No"), 1);
}

TEST(MatchGeneratedAnswer, WholeWordsOnly) {
  const auto task = make_task({{"yes", {"Yes"}}, {"no", {"No"}}, {"red", {"Red"}}}, ScoringMode::Generate);
  EXPECT_EQ(navee::match_generated_answer(task, "Not sure"), -1);
  EXPECT_EQ(navee::match_generated_answer(task, "Nobody"), -1);
  EXPECT_EQ(navee::match_generated_answer(task, "Redundant"), -1);
  EXPECT_EQ(navee::match_generated_answer(task, "Red-ish"), 2);
  EXPECT_EQ(navee::match_generated_answer(task, "Yesterday"), -1);
}

TEST(MatchGeneratedAnswer, TheLongestMatchingFormWins) {
  const auto task = make_task({{"red", {"Red", "red"}}, {"red_orange", {"red orange"}}}, ScoringMode::Generate);
  EXPECT_EQ(navee::match_generated_answer(task, "Red orange light"), 1);
  EXPECT_EQ(navee::match_generated_answer(task, "Red light"), 0);
  EXPECT_EQ(navee::match_generated_answer(task, "red"), 0);
}

TEST(MatchGeneratedAnswer, NothingMatches) {
  const auto task = make_task({{"yes", {"Yes"}}, {"no", {"No"}}}, ScoringMode::Generate);
  EXPECT_EQ(navee::match_generated_answer(task, ""), -1);
  EXPECT_EQ(navee::match_generated_answer(task, "   ..."), -1);
  EXPECT_EQ(navee::match_generated_answer(task, "Maybe"), -1);
  EXPECT_EQ(navee::match_generated_answer(task, "Ye"), -1);
}

// ---- argmax ------------------------------------------------------------------------------------------

TEST(ArgmaxLabel, HighestThenLowestIndexOnTies) {
  EXPECT_EQ(navee::argmax_label(std::vector<float>{0.1f, 0.7f, 0.2f}), 1);
  EXPECT_EQ(navee::argmax_label(std::vector<float>{0.4f, 0.2f, 0.4f}), 0);
  EXPECT_EQ(navee::argmax_label(std::vector<float>{0.25f, 0.25f, 0.25f, 0.25f}), 0);
  EXPECT_EQ(navee::argmax_label(std::vector<float>{std::nanf(""), 0.1f, 0.05f}), 1);
  EXPECT_EQ(navee::argmax_label(std::vector<float>{}), -1);
}

}  // namespace
