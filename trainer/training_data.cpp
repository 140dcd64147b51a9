#include "training_data.hpp"

#include "demo_generate.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/crop.hpp>
#include <navee/model/prompt_template.hpp>

#include <algorithm>

namespace navee::trainer {

std::vector<TaskPrompt> make_task_prompts(const std::vector<TaskDefinition>& tasks, const Tokenizer& tokenizer) {
  std::vector<TaskPrompt> out;
  for (const auto& t : tasks) {
    TaskPrompt p{t, {}, {}, {}};
    const auto chunks = tokenize_prompt(tokenizer, apply_prompt_template(PromptTemplate::Vicuna, t.question, true));
    if (chunks.size() != 3 || chunks[0].kind != PromptChunk::Kind::Text || chunks[1].kind != PromptChunk::Kind::Image ||
        chunks[2].kind != PromptChunk::Kind::Text)
      fail("task '{}': the vicuna prompt should be text, image, text", t.id);
    p.prefix = chunks[0].tokens;
    p.suffix = chunks[2].tokens;
    const LabelForms forms = tokenize_labels(t, tokenizer);
    p.answers.resize(t.labels.size());
    for (size_t f = 0; f < forms.tokens.size(); ++f) {
      auto& a = p.answers[static_cast<size_t>(forms.label[f])];
      if (a.empty()) {  // the label's first form is what the model learns to say
        a = forms.tokens[f];
        a.push_back(tokenizer.eos_id());
      }
    }
    for (size_t l = 0; l < p.answers.size(); ++l)
      if (p.answers[l].empty()) fail("task '{}': label '{}' has no answer tokens", t.id, t.labels[l].name);
    out.push_back(std::move(p));
  }
  return out;
}

ExampleStream::ExampleStream(std::vector<TaskPrompt> prompts, uint64_t seed, int image_size, ImageNormalization norm,
                             uint64_t first_frame)
    : prompts_(std::move(prompts)),
      seed_(seed),
      image_size_(image_size),
      norm_(norm),
      first_frame_(first_frame),
      next_frame_(first_frame),
      queues_(prompts_.size()) {}

void ExampleStream::render_next_frame() {
  const auto frame = demo::generate_frame(seed_, next_frame_++);
  for (const auto& r : frame.records) {
    const auto it = std::find_if(prompts_.begin(), prompts_.end(), [&](const TaskPrompt& p) { return p.task.id == r.task; });
    if (it == prompts_.end()) continue;
    const int label = it->task.label_index(r.label);
    if (label < 0) fail("generator record of task '{}' has unknown label '{}'", r.task, r.label);
    std::optional<BoundingBox> box;
    if (r.box) box = BoundingBox{double(r.box->x), double(r.box->y), double(r.box->width), double(r.box->height)};
    const ImageRGB8 crop = crop_for_task(it->task, box, frame.image);
    const ImageRGB8 tile = preprocess_llava15(crop, image_size_, Llava15Mode::kPadToSquare, norm_);
    queues_[static_cast<size_t>(it - prompts_.begin())].push_back(Example{normalize_to_chw(tile, norm_), label});
  }
}

Batch ExampleStream::next(int task, int batch_size) {
  auto& q = queues_.at(static_cast<size_t>(task));
  // A frame gives every task some records; a task absent from many frames in a row means the generator
  // does not make it.
  for (int tries = 0; static_cast<int>(q.size()) < batch_size; ++tries) {
    if (tries > 100000) fail("the scene generator gave no records of task '{}'", prompts_[size_t(task)].task.id);
    render_next_frame();
  }
  const TaskPrompt& p = prompts_[static_cast<size_t>(task)];
  size_t answer_len = 0;
  for (const auto& a : p.answers) answer_len = std::max(answer_len, a.size());
  const int64_t s = image_size_, b = batch_size;
  const int64_t n_in = static_cast<int64_t>(p.suffix.size() + answer_len - 1);
  Batch out;
  out.task = task;
  out.pixels = torch::empty({b, 3, s, s});
  out.prefix = torch::empty({b, static_cast<int64_t>(p.prefix.size())}, torch::kLong);
  out.suffix = torch::empty({b, n_in}, torch::kLong);
  out.targets = torch::full({b, static_cast<int64_t>(answer_len)}, -100, torch::kLong);
  auto prefix = out.prefix.accessor<int64_t, 2>();
  auto suffix = out.suffix.accessor<int64_t, 2>();
  auto targets = out.targets.accessor<int64_t, 2>();
  for (int64_t i = 0; i < b; ++i) {
    Example e = std::move(q.front());
    q.pop_front();
    std::copy(e.pixels.begin(), e.pixels.end(), out.pixels[i].data_ptr<float>());
    for (size_t j = 0; j < p.prefix.size(); ++j) prefix[i][static_cast<int64_t>(j)] = p.prefix[j];
    const auto& a = p.answers[static_cast<size_t>(e.label)];
    for (int64_t j = 0; j < n_in; ++j) {
      const size_t at = static_cast<size_t>(j);
      // Teacher forcing: the answer's tokens but the last follow the suffix; a shorter answer is padded
      // with its EOS (its positions carry no loss and, causally, change nothing before them).
      suffix[i][j] = at < p.suffix.size() ? p.suffix[at]
                                         : a[std::min(at - p.suffix.size(), a.size() - 1)];
    }
    for (size_t j = 0; j < a.size(); ++j) targets[i][static_cast<int64_t>(j)] = a[j];
    out.labels.push_back(e.label);
  }
  return out;
}

}  // namespace navee::trainer
