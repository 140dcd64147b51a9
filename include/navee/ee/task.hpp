#pragma once
// Driving tasks for Nav-EE profiling and runtime: a question asked about a frame (or an object's crop) and
// the labels that answer it. Loaded from YAML (config/tasks/*.yaml), validated on load:
//
//   tasks:
//     - id: traffic_light_state
//       question: "What colour is the traffic light? Answer with one word: red, yellow, green or off."
//       labels:
//         - {name: red,    answers: [Red, red]}
//         - {name: yellow, answers: [Yellow, yellow, Amber]}
//         ...
//       scoring: first-token      # first-token (default) | sequence | generate
//       crop: {mode: box, margin: 0.25, min_size: 32}   # or {mode: frame} (default)
//       max_answer_tokens: 8      # generate mode
//
// Label scoring (ARCHITECTURE.md): answer strings are tokenized as continuations of the prompt (with
// SentencePiece: the leading-space piece, "▁Red"); a label's probability is the sum over its forms of the
// softmax over all the task's forms.

#include <navee/io/manifest.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

class Tokenizer;

enum class ScoringMode {
  FirstToken,  // each form's first answer token at the answer position (labels need distinct first tokens)
  Sequence,    // teacher-forced log-probability of each form's whole answer
  Generate,    // greedy answer at the exit layer, matched against the answer strings
};
std::string_view scoring_mode_name(ScoringMode m);  // first-token | sequence | generate
std::optional<ScoringMode> scoring_mode_from_name(std::string_view name);

struct CropPolicy {
  enum class Mode { Frame, Box } mode = Mode::Frame;
  double margin = 0.2;  // box mode: added on each side, as a share of the box's width/height
  int min_size = 0;     // box mode: the crop is grown (around its centre) to at least this many pixels
};

struct TaskLabel {
  std::string name;
  std::vector<std::string> answers;  // surface forms; at least one
};

struct TaskDefinition {
  std::string id;
  std::string description;
  std::string question;  // user text; the prompt template wraps it and puts the image first
  std::vector<TaskLabel> labels;
  ScoringMode scoring = ScoringMode::FirstToken;
  CropPolicy crop;
  int max_answer_tokens = 8;
  std::string source;  // "FILE:LINE" of the definition, for messages
  // Index of the label named `name`, or -1.
  int label_index(std::string_view name) const;
  std::vector<std::string> label_names() const;
};

// One file holds a `tasks:` list. Errors name the file, the line and the key (unknown keys, duplicate
// ids or labels, empty answers, unknown scoring or crop modes, negative margins). A folder given here is
// read as the overload below reads it. The schema, every key and its default: docs/tasks.md.
std::vector<TaskDefinition> load_tasks(const std::filesystem::path& path);
// Several files or folders (every *.yaml inside, sorted); ids must be unique across them.
std::vector<TaskDefinition> load_tasks(std::span<const std::filesystem::path> paths);
const TaskDefinition& find_task(std::span<const TaskDefinition> tasks, std::string_view id);  // throws naming the known ids
// Task id -> label names, for checking a manifest against the tasks (ManifestLoadOptions::known_labels).
ManifestLoadOptions::KnownLabels known_labels(std::span<const TaskDefinition> tasks);

// A task's answer forms tokenized as they continue the prompt.
struct LabelForms {
  std::vector<int> label;                          // per form: index of its label
  std::vector<std::vector<int32_t>> tokens;        // per form: answer tokens (leading-space rule, no BOS)
  std::vector<int32_t> first_tokens;               // per form: tokens[f][0]
  int n_labels = 0;
};
// Throws for FirstToken scoring when two labels' forms share a first token (naming both labels, the token
// piece, and suggesting `scoring: sequence` or `generate`). Forms of the same label may share one; in
// FirstToken mode such a form is kept once (the first), so that its score is not counted twice in the
// softmax. Answers of different labels that tokenize identically are an error in every mode. The forms are
// therefore not always one per answer string: go by `label`, never by answer positions.
LabelForms tokenize_labels(const TaskDefinition& task, const Tokenizer& tokenizer);

// Label probabilities from per-form scores (first-token: the forms' first-token logits; sequence: the
// forms' summed log-probabilities): softmax over the forms, summed per label. [n_labels]
std::vector<float> label_probabilities(const LabelForms& forms, std::span<const float> form_scores);

// Generate mode: the label whose answer string the generated text starts with (case-insensitive, after
// trimming spaces and leading punctuation; the longest matching form wins), or -1. Whole words only: "No"
// does not match "Not sure", "Red" does not match "Redundant"; "Yes, there is" matches "Yes".
int match_generated_answer(const TaskDefinition& task, std::string_view generated);

// The label with the highest probability (the lowest index on ties); NaN entries are skipped; -1 when
// nothing is left.
int argmax_label(std::span<const float> probabilities);

}  // namespace navee
