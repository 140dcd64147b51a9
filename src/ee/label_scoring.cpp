// From a task's labels to the scores the profiler and the runtime compare: answer forms tokenized as the
// prompt's continuation, label probabilities from per-form scores, and string matching for generate mode.

#include <navee/core/error.hpp>
#include <navee/ee/task.hpp>
#include <navee/model/tokenizer.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace navee {
namespace {

std::string_view label_name(const TaskDefinition& task, int label) { return task.labels[static_cast<size_t>(label)].name; }

[[noreturn]] void fail_shared_first_token(const TaskDefinition& task, const Tokenizer& tokenizer, int label_a,
                                          std::string_view answer_a, int label_b, std::string_view answer_b,
                                          int32_t token) {
  fail("{}: task '{}': labels '{}' (answer '{}') and '{}' (answer '{}') both start with the token '{}' (id {}), so "
       "first-token scoring cannot tell them apart. Reword the answers so that they start differently, or set "
       "`scoring: sequence` (scores each whole answer) or `scoring: generate` (matches the greedy answer "
       "against the answer strings)",
       task.source, task.id, label_name(task, label_a), answer_a, label_name(task, label_b), answer_b,
       tokenizer.piece(token), token);
}

bool is_word_byte(unsigned char c) { return std::isalnum(c) != 0 || c >= 0x80; }

// Leading spaces and punctuation go: models often answer '"Red"', ': red' or '- Yes'.
std::string_view trim_leading(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (std::isspace(c) == 0 && std::ispunct(c) == 0) break;
    ++i;
  }
  return s.substr(i);
}

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

std::string_view scoring_mode_name(ScoringMode m) {
  switch (m) {
    case ScoringMode::FirstToken: return "first-token";
    case ScoringMode::Sequence: return "sequence";
    case ScoringMode::Generate: return "generate";
  }
  return "unknown";
}

std::optional<ScoringMode> scoring_mode_from_name(std::string_view name) {
  for (const ScoringMode m : {ScoringMode::FirstToken, ScoringMode::Sequence, ScoringMode::Generate})
    if (scoring_mode_name(m) == name) return m;
  return std::nullopt;
}

LabelForms tokenize_labels(const TaskDefinition& task, const Tokenizer& tokenizer) {
  // The answer follows the prompt ("... ASSISTANT:" then " Red"), so it carries SentencePiece's leading
  // space and no BOS: "Red" becomes "▁Red", the token the model would emit.
  Tokenizer::EncodeOptions options;
  options.add_bos = false;
  options.add_space_prefix = true;
  options.add_eos = false;

  LabelForms forms;
  forms.n_labels = static_cast<int>(task.labels.size());
  std::vector<std::string_view> answer_of;  // per kept form, for messages
  for (size_t li = 0; li < task.labels.size(); ++li) {
    const int label = static_cast<int>(li);
    for (const std::string& answer : task.labels[li].answers) {
      std::vector<int32_t> tokens = tokenizer.encode(answer, options);
      if (tokens.empty()) fail("{}: task '{}': answer '{}' of label '{}' gives no tokens", task.source, task.id, answer, task.labels[li].name);
      bool duplicate = false;
      for (size_t f = 0; f < forms.tokens.size() && !duplicate; ++f) {
        const bool same_label = forms.label[f] == label;
        if (task.scoring == ScoringMode::FirstToken && forms.first_tokens[f] == tokens.front()) {
          if (!same_label) fail_shared_first_token(task, tokenizer, forms.label[f], answer_of[f], label, answer, tokens.front());
          // Two forms of one label with the same first token are one score: counting it twice in the
          // softmax would tilt the probabilities toward that label.
          duplicate = true;
        } else if (forms.tokens[f] == tokens) {
          if (!same_label)
            fail("{}: task '{}': answers '{}' (label '{}') and '{}' (label '{}') give the same tokens", task.source,
                 task.id, answer_of[f], label_name(task, forms.label[f]), answer, task.labels[li].name);
          duplicate = true;
        }
      }
      if (duplicate) continue;
      forms.label.push_back(label);
      forms.first_tokens.push_back(tokens.front());
      forms.tokens.push_back(std::move(tokens));
      answer_of.push_back(answer);
    }
  }
  return forms;
}

std::vector<float> label_probabilities(const LabelForms& forms, std::span<const float> form_scores) {
  const size_t n = forms.label.size();
  if (form_scores.size() != n) fail("label_probabilities: {} form scores for {} answer forms", form_scores.size(), n);
  if (forms.n_labels < 1) fail("label_probabilities: the forms name no labels");
  for (size_t f = 0; f < n; ++f) {
    if (forms.label[f] < 0 || forms.label[f] >= forms.n_labels)
      fail("label_probabilities: form {} names label {} of {}", f, forms.label[f], forms.n_labels);
    if (std::isnan(form_scores[f])) fail("label_probabilities: the score of form {} is NaN", f);
  }
  std::vector<float> probabilities(static_cast<size_t>(forms.n_labels), 0.0f);
  if (n == 0) return probabilities;

  // Softmax relative to the largest score, in double: logits of tens and summed log-probabilities of
  // hundreds would overflow exp() as they are. Infinite scores are limits: all -inf (nothing scored)
  // shares the mass evenly, +inf scores take all of it.
  const double top = *std::max_element(form_scores.begin(), form_scores.end());
  std::vector<double> weights(n);
  for (size_t f = 0; f < n; ++f) {
    const double s = form_scores[f];
    if (std::isinf(top)) weights[f] = (s == top) ? 1.0 : 0.0;
    else weights[f] = std::exp(s - top);
  }
  double total = 0.0;
  for (const double w : weights) total += w;
  std::vector<double> sums(probabilities.size(), 0.0);
  for (size_t f = 0; f < n; ++f) sums[static_cast<size_t>(forms.label[f])] += weights[f];
  for (size_t l = 0; l < sums.size(); ++l) probabilities[l] = static_cast<float>(sums[l] / total);
  return probabilities;
}

int match_generated_answer(const TaskDefinition& task, std::string_view generated) {
  const std::string_view text = trim_leading(generated);
  int best = -1;
  size_t best_length = 0;
  for (size_t li = 0; li < task.labels.size(); ++li) {
    for (const std::string& answer_string : task.labels[li].answers) {
      // The answer is normalised like the text, so an answer written "(a)" still matches "(a)".
      const std::string_view answer = trim_leading(answer_string);
      if (answer.empty() || answer.size() > text.size() || answer.size() <= best_length) continue;
      if (!equal_ignoring_case(text.substr(0, answer.size()), answer)) continue;
      // Whole words only: "No" must not match "Not sure", nor "Red" match "Redundant".
      if (answer.size() < text.size() && is_word_byte(static_cast<unsigned char>(answer.back())) &&
          is_word_byte(static_cast<unsigned char>(text[answer.size()])))
        continue;
      best = static_cast<int>(li);
      best_length = answer.size();
    }
  }
  return best;
}

int argmax_label(std::span<const float> probabilities) {
  int best = -1;
  for (size_t i = 0; i < probabilities.size(); ++i) {
    if (std::isnan(probabilities[i])) continue;
    if (best < 0 || probabilities[i] > probabilities[static_cast<size_t>(best)]) best = static_cast<int>(i);
  }
  return best;
}

}  // namespace navee
