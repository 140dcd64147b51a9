// The shared multi-task pass (multi_task.hpp). Positions in the session, per frame:
//   [0, a)  system text      kept across frames, evaluated to sys_depth (>= every exit so far)
//   [a, b)  one view's rows  evaluated to the deepest exit among the tasks on that view
//   [b, c)  one question     evaluated to its task's exit; truncated back to b for the next task
// Escalation deepens each segment in that order (deepen() needs earlier positions first), from the
// residuals kept at the depth each segment was last run to.

#include <navee/core/error.hpp>
#include <navee/core/stopwatch.hpp>
#include <navee/ee/crop.hpp>
#include <navee/ee/token_scores.hpp>
#include <navee/model/multimodal.hpp>
#include <navee/runtime/multi_task.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

namespace navee::runtime {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

// Not in the anonymous namespace: MultiTaskRunner::Impl (external linkage) holds one.
namespace multi_task_detail {

// A segment of positions with the residual after the last block it was run through.
struct Segment {
  int64_t pos0 = 0, n = 0;
  int depth = 0;
  std::vector<float> residual;
};

}  // namespace multi_task_detail
using multi_task_detail::Segment;

struct MultiTaskRunner::Impl {
  std::shared_ptr<const LlamaModel> model;
  std::shared_ptr<const ClipVisionModel> clip;
  std::vector<TaskDefinition> tasks;
  MultiTaskOptions options;
  std::optional<Tokenizer> tokenizer;
  struct Prepared {
    LabelForms forms;
    std::vector<int32_t> system;    // tokens before the image
    std::vector<int32_t> question;  // tokens after it
  };
  std::map<std::string, Prepared, std::less<>> prepared;
  std::unique_ptr<DecoderSession> session;
  int touched = 0;

  // The system segment kept across frames.
  std::vector<int32_t> system_tokens;
  Segment system;
  bool system_valid = false;

  const Prepared& prep(std::string_view id) const {
    const auto it = prepared.find(id);
    if (it == prepared.end()) (void)find_task(tasks, id);  // throws naming the known ids
    return it->second;
  }

  void note_depth(int d) { touched = std::max(touched, d); }

  // Runs `tokens` (or image rows) as a new segment at the end of the cache, at `depth`.
  Segment eval_segment(std::span<const int32_t> tokens, const ImageEmbedding* image, int depth) {
    Segment s;
    s.pos0 = session->n_past();
    s.depth = depth;
    EvalRequest r;
    r.exit_layer = depth;
    r.logits = LogitsFor::None;
    r.residual_out = &s.residual;
    if (image != nullptr) {
      session->eval_embeddings(image->rows, image->n_rows, r);
      s.n = image->n_rows;
    } else {
      session->eval_tokens(tokens, r);
      s.n = static_cast<int64_t>(tokens.size());
    }
    note_depth(depth);
    return s;
  }

  void deepen(Segment& s, int depth) {
    if (s.depth >= depth) return;
    EvalRequest r;
    r.logits = LogitsFor::None;
    std::vector<float> out;
    r.residual_out = &out;
    session->deepen(s.pos0, s.residual, s.n, s.depth, depth, r);
    s.residual = std::move(out);
    s.depth = depth;
    note_depth(depth);
  }

  // Puts the system text in the cache at >= depth, reusing what is there.
  double ensure_system(const std::vector<int32_t>& tokens, int depth) {
    const auto t0 = Clock::now();
    if (system_valid && system_tokens == tokens && session->n_past() >= system.n) {
      deepen(system, depth);
    } else {
      session->truncate(0);
      system_valid = false;
      system_tokens = tokens;
      system = tokens.empty() ? Segment{} : eval_segment(tokens, nullptr, depth);
      if (tokens.empty()) system.depth = model->n_layer();  // nothing to deepen
      system_valid = true;
    }
    session->truncate(system.n);
    return ms_since(t0);
  }

  // Scores the task's labels from the question segment's residual (and, for sequence and generate
  // scoring, further tokens at the same depth). Leaves the cache at the end of the question.
  void score(const TaskDefinition& t, const Prepared& p, const Segment& q, TaskResult& out) {
    const int64_t n_embd = model->n_embd();
    const auto last = std::span<const float>(q.residual).subspan(static_cast<size_t>((q.n - 1) * n_embd),
                                                                 static_cast<size_t>(n_embd));
    const LabelForms& f = p.forms;
    std::vector<float> probs;
    out.probs.clear();
    if (t.scoring == ScoringMode::FirstToken) {
      // The lens restricted to the forms' first tokens: those rows of the output matrix, not all n_vocab.
      probs = label_probabilities(f, session->head(last, 1, f.first_tokens));
    } else {
      const std::vector<float> first = session->head(last, 1);
      const int64_t answer_pos = session->n_past();
      if (t.scoring == ScoringMode::Sequence) {
        std::vector<float> scores(f.tokens.size(), 0.0f);
        for (size_t form = 0; form < f.tokens.size(); ++form) {
          const auto& toks = f.tokens[form];
          scores[form] = token_log_prob(first, toks[0]);
          if (toks.size() > 1) {
            EvalRequest r;
            r.exit_layer = q.depth;
            r.logits = LogitsFor::All;
            const auto rows = session->eval_tokens(std::span<const int32_t>(toks.data(), toks.size() - 1), r);
            const auto V = static_cast<size_t>(model->n_vocab());
            for (size_t j = 1; j < toks.size(); ++j)
              scores[form] += token_log_prob(std::span<const float>(rows).subspan((j - 1) * V, V), toks[j]);
            session->truncate(answer_pos);
          }
        }
        probs = label_probabilities(f, scores);
      } else {  // Generate: a greedy answer at the exit, matched against the answer strings
        std::vector<int32_t> answer{argmax_token(first)};
        EvalRequest r;
        r.exit_layer = q.depth;
        while (static_cast<int>(answer.size()) < t.max_answer_tokens && answer.back() != tokenizer->eos_id())
          answer.push_back(argmax_token(session->eval_tokens(std::span<const int32_t>(&answer.back(), 1), r)));
        if (answer.back() == tokenizer->eos_id()) answer.pop_back();
        session->truncate(answer_pos);
        const int label = match_generated_answer(t, tokenizer->decode(answer));
        out.label = label >= 0 ? t.labels[static_cast<size_t>(label)].name : "";
        out.confidence = label >= 0 ? 1.0 : 0.0;  // a generated answer has no probability: named or not
        if (label >= 0) out.probs[out.label] = 1.0;
        return;
      }
    }
    const int best = argmax_label(probs);
    out.label = best >= 0 ? t.labels[static_cast<size_t>(best)].name : "";
    out.confidence = best >= 0 ? probs[static_cast<size_t>(best)] : 0.0;
    for (size_t l = 0; l < probs.size(); ++l) out.probs[t.labels[l].name] = probs[l];
  }

  void check_exit(const TaskRequest& r) const {
    if (r.exit_layer < 1 || r.exit_layer > model->n_layer())
      fail("task '{}': exit layer {} is outside 1 .. {} (the model's blocks)", r.task, r.exit_layer, model->n_layer());
  }

  // The pixels a request looks at: a box task without an ROI looks at the whole frame (the caller has
  // flagged it no_roi).
  PixelRect rect_of(const ImageRGB8& frame, const TaskDefinition& t, const std::optional<BoundingBox>& roi) const {
    if (t.crop.mode == CropPolicy::Mode::Box && !roi) return {0, 0, frame.width, frame.height};
    return task_crop_rect(t, roi, frame.width, frame.height);
  }

  TaskResult new_result(const TaskRequest& r) const {
    TaskResult out;
    out.task = r.task;
    out.planned_exit = r.exit_layer;
    out.exit_layer = r.exit_layer;
    out.fallback = r.fallback;
    out.fallback_reason = r.fallback_reason;
    out.roi = r.roi;
    return out;
  }
};

MultiTaskRunner::MultiTaskRunner(std::shared_ptr<const LlamaModel> model, std::shared_ptr<const ClipVisionModel> clip,
                                 std::vector<TaskDefinition> tasks, const MultiTaskOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.model = std::move(model);
  m.clip = std::move(clip);
  m.tasks = std::move(tasks);
  m.options = options;
  check_vision_fits_text(*m.clip, *m.model);
  m.tokenizer = Tokenizer::from_gguf(m.model->file());
  for (const auto& t : m.tasks) {
    const auto chunks = tokenize_prompt(*m.tokenizer, apply_prompt_template(options.prompt_template, t.question, true));
    Impl::Prepared p;
    p.forms = tokenize_labels(t, *m.tokenizer);
    size_t i = 0;
    if (i < chunks.size() && chunks[i].kind == PromptChunk::Kind::Text) p.system = chunks[i++].tokens;
    if (i + 2 != chunks.size() || chunks[i].kind != PromptChunk::Kind::Image || chunks[i + 1].kind != PromptChunk::Kind::Text)
      fail("task '{}' ({}): the prompt must be [text] <image> question: one image, then the question's text", t.id, t.source);
    p.question = chunks[i + 1].tokens;
    m.prepared.emplace(t.id, std::move(p));
  }
  if (options.escalation_step < 0) fail("escalation step {} must be >= 0", options.escalation_step);
  SessionOptions so;
  so.n_ctx = options.n_ctx > 0 ? options.n_ctx : 4096;
  so.n_threads = options.n_threads;
  so.numerics = options.numerics;
  so.max_depth = m.model->n_layer();  // escalation may go to L; untouched cache pages cost nothing
  so.prefetch_depth = std::clamp(options.prefetch_depth, 0, m.model->n_layer());
  m.session = std::make_unique<DecoderSession>(m.model, so);
}

MultiTaskRunner::~MultiTaskRunner() = default;

MultiTaskOutput MultiTaskRunner::run(const ImageRGB8& frame, std::span<const TaskRequest> requests) {
  Impl& m = *impl_;
  MultiTaskOutput out;
  out.tasks.resize(requests.size());
  const int L = m.model->n_layer();
  // Views in order of first appearance; the system text's depth covers every exit of the frame.
  struct View {
    PixelRect rect;
    std::vector<size_t> members;
    int depth = 0;
  };
  std::vector<View> views;
  int deepest = 0;
  const std::vector<int32_t>* system_tokens = nullptr;
  for (size_t i = 0; i < requests.size(); ++i) {
    m.check_exit(requests[i]);
    const TaskDefinition& task = find_task(m.tasks, requests[i].task);
    const auto& p = m.prep(task.id);
    if (system_tokens != nullptr && *system_tokens != p.system)
      fail("task '{}': its prompt's text before the image differs from the other tasks'; run them separately", task.id);
    system_tokens = &p.system;
    const PixelRect rect = m.rect_of(frame, task, requests[i].roi);
    auto v = std::find_if(views.begin(), views.end(), [&](const View& x) { return x.rect == rect; });
    if (v == views.end()) v = views.insert(views.end(), View{rect, {}, 0});
    v->members.push_back(i);
    v->depth = std::max(v->depth, requests[i].exit_layer);
    deepest = std::max(deepest, requests[i].exit_layer);
  }
  if (requests.empty()) return out;
  out.prefill_ms += m.ensure_system(*system_tokens, deepest);
  const bool escalate = m.options.confidence_tau > 0;

  for (const View& v : views) {
    m.session->truncate(m.system.n);
    const ImageRGB8 pixels = crop_to_rect(frame, v.rect);
    const ImageEmbedding e = embed_image(*m.clip, pixels, m.options.image_options, m.session->pool());
    out.preprocess_ms += e.preprocess_ms;
    out.vision_ms += e.vision_ms;
    auto t0 = Clock::now();
    Segment image = m.eval_segment({}, &e, v.depth);
    out.prefill_ms += ms_since(t0);
    if (!escalate) image.residual = {};  // never deepened: do not keep a frame's worth of rows
    const int64_t image_end = m.session->n_past();

    for (size_t i : v.members) {
      const TaskRequest& r = requests[i];
      const TaskDefinition& task = find_task(m.tasks, r.task);
      const auto& p = m.prep(task.id);
      TaskResult& res = out.tasks[i];
      res = m.new_result(r);
      m.session->truncate(image_end);
      t0 = Clock::now();
      Segment q = m.eval_segment(p.question, nullptr, r.exit_layer);
      m.score(task, p, q, res);
      res.ms = ms_since(t0);
      const bool can_escalate = escalate && task.scoring != ScoringMode::Generate;
      if (can_escalate && res.confidence < m.options.confidence_tau && q.depth < L) {
        const auto te = Clock::now();
        res.escalation_path.push_back(q.depth);
        const double first_confidence = res.confidence;
        while (res.confidence < m.options.confidence_tau && q.depth < L) {
          const int next = m.options.escalation_step > 0 ? std::min(L, q.depth + m.options.escalation_step) : L;
          m.session->truncate(q.pos0 + q.n);  // drop answer tokens of sequence scoring
          m.deepen(m.system, next);
          m.deepen(image, next);
          m.deepen(q, next);
          m.score(task, p, q, res);
          res.escalation_path.push_back(next);
        }
        res.exit_layer = q.depth;
        res.escalation_ms = ms_since(te);
        res.ms += res.escalation_ms;
        const std::string why = fmt::format("top probability {:.3f} under tau {:.3f} at exit {}: continued to exit {}",
                                            first_confidence, m.options.confidence_tau, res.planned_exit, res.exit_layer);
        fallback::append(res.fallback, res.fallback_reason, fallback::kLowConfidence, why);
      }
      out.tasks_ms += res.ms;
      out.deepest_exit = std::max(out.deepest_exit, res.exit_layer);
    }
  }
  m.session->truncate(m.system.n);
  return out;
}

double MultiTaskRunner::prepare_system_text(int depth) {
  Impl& m = *impl_;
  if (m.tasks.empty()) return 0;
  depth = std::clamp(depth, 1, m.model->n_layer());
  const auto& system = m.prep(m.tasks.front().id).system;
  if (m.system_valid && m.system_tokens == system && m.system.depth >= depth && m.session->n_past() >= m.system.n) return 0;
  return m.ensure_system(system, depth);
}

MultiTaskOutput MultiTaskRunner::run_separately(const ImageRGB8& frame, std::span<const TaskRequest> requests) {
  Impl& m = *impl_;
  MultiTaskOutput out;
  m.system_valid = false;
  for (const TaskRequest& r : requests) {
    m.check_exit(r);
    const TaskDefinition& task = find_task(m.tasks, r.task);
    const auto& p = m.prep(task.id);
    TaskResult res = m.new_result(r);
    m.session->truncate(0);
    const ImageEmbedding e = embed_image(*m.clip, crop_to_rect(frame, m.rect_of(frame, task, r.roi)), m.options.image_options, m.session->pool());
    out.preprocess_ms += e.preprocess_ms;
    out.vision_ms += e.vision_ms;
    auto t0 = Clock::now();
    if (!p.system.empty()) m.eval_segment(p.system, nullptr, r.exit_layer);
    m.eval_segment({}, &e, r.exit_layer);
    out.prefill_ms += ms_since(t0);
    t0 = Clock::now();
    const Segment q = m.eval_segment(p.question, nullptr, r.exit_layer);
    m.score(task, p, q, res);
    res.ms = ms_since(t0);
    out.tasks_ms += res.ms;
    out.deepest_exit = std::max(out.deepest_exit, r.exit_layer);
    out.tasks.push_back(std::move(res));
  }
  m.session->truncate(0);
  return out;
}

const LlamaModel& MultiTaskRunner::model() const { return *impl_->model; }
std::shared_ptr<const LlamaModel> MultiTaskRunner::model_ptr() const { return impl_->model; }
const std::vector<TaskDefinition>& MultiTaskRunner::tasks() const { return impl_->tasks; }
const TaskDefinition& MultiTaskRunner::task(std::string_view id) const { return find_task(impl_->tasks, id); }
DecoderSession& MultiTaskRunner::session() { return *impl_->session; }
int MultiTaskRunner::touched_depth() const { return impl_->touched; }

}  // namespace navee::runtime
