#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/svg_chart.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/multimodal.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

namespace navee {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::vector<int32_t> random_prompt(int n, int64_t n_vocab, uint64_t seed) {
  std::vector<int32_t> ids(static_cast<size_t>(n));
  uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
  const int64_t lo = std::min<int64_t>(3, n_vocab - 1);  // skip <unk>, <s>, </s> where the vocabulary has them
  for (auto& id : ids) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    id = static_cast<int32_t>(lo + static_cast<int64_t>(s % static_cast<uint64_t>(n_vocab - lo)));
  }
  if (!ids.empty()) ids[0] = 1;
  return ids;
}

struct Timing {
  double prefill_ms, decode_ms;
};

// What one timed run prefills: random ids, or a real prompt of text chunks and image rows.
struct PromptSpec {
  std::vector<int32_t> ids;
  const ExitLatencyOptions* mm = nullptr;  // chunks + images when set
  int64_t n_positions() const {
    return mm == nullptr ? static_cast<int64_t>(ids.size()) : prompt_positions(mm->chunks, mm->images);
  }
};

Timing run_once(const std::shared_ptr<const LlamaModel>& model, int k, const PromptSpec& prompt, int n_decode,
                int n_threads) {
  using clock = std::chrono::steady_clock;
  SessionOptions opt;
  opt.max_depth = k;
  opt.n_threads = n_threads;
  opt.n_ctx = prompt.n_positions() + n_decode + 1;
  DecoderSession s(model, opt);
  const auto t0 = clock::now();
  std::vector<float> logits = prompt.mm != nullptr ? eval_prompt(s, prompt.mm->chunks, prompt.mm->images) : s.eval_tokens(prompt.ids);
  const auto t1 = clock::now();
  for (int i = 0; i < n_decode; ++i) {
    const auto next = static_cast<int32_t>(std::max_element(logits.begin(), logits.end()) - logits.begin());
    logits = s.eval_tokens(std::span<const int32_t>(&next, 1));
  }
  const auto t2 = clock::now();
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  return {ms(t1 - t0), n_decode > 0 ? ms(t2 - t1) / n_decode : 0.0};
}

}  // namespace

std::vector<int> quarter_exits(int n_layer) {
  std::vector<int> out;
  for (int q = 1; q <= 4; ++q) {
    const int k = std::max(1, (n_layer * q + 2) / 4);
    if (out.empty() || out.back() != k) out.push_back(k);
  }
  out.back() = n_layer;
  return out;
}

std::vector<ExitLatencyRow> measure_exit_latency(std::shared_ptr<const LlamaModel> model,
                                                 const ExitLatencyOptions& o, Progress* progress) {
  const int L = model->n_layer();
  std::vector<int> exits = o.exits.empty() ? quarter_exits(L) : o.exits;
  for (int k : exits)
    if (k < 1 || k > L) fail("exit layer {} is out of range: the model has {} blocks (use 1 .. {})", k, L, L);
  const bool real_prompt = !o.chunks.empty();
  if (!real_prompt && o.n_prompt < 1) fail("the prompt must have at least one token (got {})", o.n_prompt);
  if (o.n_decode < 0 || o.repeats < 1) fail("decode count must be >= 0 and repeats >= 1");
  PromptSpec prompt;
  if (real_prompt)
    prompt.mm = &o;
  else
    prompt.ids = random_prompt(o.n_prompt, model->n_vocab(), o.seed);

  // One untimed run at full depth pages every weight in, so the first exit measured is not penalised.
  run_once(model, *std::max_element(exits.begin(), exits.end()), prompt, std::min(o.n_decode, 2), o.n_threads);

  std::vector<ExitLatencyRow> rows;
  for (int k : exits) {
    std::vector<double> pre, dec;
    for (int r = 0; r < o.repeats; ++r) {
      const Timing t = run_once(model, k, prompt, o.n_decode, o.n_threads);
      pre.push_back(t.prefill_ms);
      dec.push_back(t.decode_ms);
      if (progress != nullptr) progress->advance();
    }
    ExitLatencyRow row;
    row.exit_layer = k;
    row.vision_ms = o.vision_ms;
    row.prefill_ms = median(pre);
    row.decode_ms = median(dec);
    row.n_prompt = static_cast<int>(prompt.n_positions());
    row.n_decode = o.n_decode;
    rows.push_back(row);
  }
  return rows;
}

VisionLatency measure_vision_latency(const ClipVisionModel& clip, const ImageRGB8& image,
                                     const LlavaImageOptions& options, int repeats, ThreadPool& pool) {
  if (repeats < 1) fail("repeats must be >= 1 (got {})", repeats);
  VisionLatency v{embed_image(clip, image, options, pool), 0.0};
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)embed_image(clip, image, options, pool);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  v.median_ms = median(ms);
  return v;
}

std::string format_exit_latency_table(const std::vector<ExitLatencyRow>& rows, int n_layer) {
  const ExitLatencyRow* full = nullptr;
  bool vision = false;
  for (const auto& r : rows) {
    if (r.exit_layer == n_layer) full = &r;
    vision = vision || r.vision_ms > 0;
  }
  std::string s = fmt::format("{:>6} {:>6} ", "exit", "of L");
  if (vision) s += fmt::format("{:>10} ", "vision ms");
  s += fmt::format("{:>12} {:>10} {:>12} {:>10} {:>11} {:>8}\n", "prefill ms", "tok/s", "decode ms/t", "tok/s",
                   "total ms", "saving");
  for (const auto& r : rows) {
    const std::string saving =
        full != nullptr && full->total_ms() > 0 ? fmt::format("{:.1f}%", 100.0 * (1.0 - r.total_ms() / full->total_ms()))
                                                : "-";
    s += fmt::format("{:>6} {:>5.0f}% ", r.exit_layer, 100.0 * r.exit_layer / n_layer);
    if (vision) s += fmt::format("{:>10.1f} ", r.vision_ms);
    s += fmt::format("{:>12.1f} {:>10.1f} {:>12.2f} {:>10.1f} {:>11.1f} {:>8}\n", r.prefill_ms, r.prefill_tokens_per_s(),
                     r.decode_ms, r.decode_tokens_per_s(), r.total_ms(), saving);
  }
  return s;
}

std::string exit_latency_json(const std::vector<ExitLatencyRow>& rows, int n_layer) {
  std::string s = fmt::format("{{\"n_layer\": {}, \"exits\": [", n_layer);
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    s += fmt::format(
        "{}{{\"exit_layer\": {}, \"n_prompt\": {}, \"n_decode\": {}, \"vision_ms\": {:.3f}, \"prefill_ms\": {:.3f}, "
        "\"prefill_tokens_per_s\": {:.2f}, \"decode_ms_per_token\": {:.3f}, \"decode_tokens_per_s\": {:.2f}, "
        "\"total_ms\": {:.3f}}}",
        i ? ", " : "", r.exit_layer, r.n_prompt, r.n_decode, r.vision_ms, r.prefill_ms, r.prefill_tokens_per_s(), r.decode_ms,
        r.decode_tokens_per_s(), r.total_ms());
  }
  return s + "]}\n";
}

std::string exit_latency_svg(const std::vector<ExitLatencyRow>& rows, int n_layer, const std::string& title) {
  ChartSeries vis, pre, dec, tot;
  vis.name = "vision (ms)";
  pre.name = "prefill (ms)";
  dec.name = "decode, all tokens (ms)";
  tot.name = "total (ms)";
  for (const auto& r : rows) {
    for (auto* s : {&vis, &pre, &dec, &tot}) s->x.push_back(r.exit_layer);
    vis.y.push_back(r.vision_ms);
    pre.y.push_back(r.prefill_ms);
    dec.y.push_back(r.decode_ms * r.n_decode);
    tot.y.push_back(r.total_ms());
  }
  ChartSpec spec;
  spec.title = title;
  spec.x_label = fmt::format("exit layer K (of {} blocks)", n_layer);
  spec.y_label = "latency (ms)";
  spec.integer_x = true;
  const bool vision = std::any_of(rows.begin(), rows.end(), [](const auto& r) { return r.vision_ms > 0; });
  if (vision) return svg_line_chart(spec, {tot, vis, pre, dec});
  return svg_line_chart(spec, {tot, pre, dec});
}

}  // namespace navee
