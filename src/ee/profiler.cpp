#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/ee/crop.hpp>
#include <navee/ee/token_scores.hpp>
#include <navee/ee/model_identity.hpp>
#include <navee/ee/profiler.hpp>
#include <navee/io/file_hash.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/multimodal.hpp>
#include <navee/model/tokenizer.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

namespace navee {

namespace {

// What the prefix cache is keyed on: the image file, the pixels the task looks at, and every prompt
// position before the question's final text chunk.
std::string prefix_key(const ManifestRecord& r, const PixelRect& rect, std::span<const PromptChunk> prefix) {
  std::string key = fmt::format("{}|{},{},{},{}|", r.image.string(), rect.x, rect.y, rect.width, rect.height);
  for (const auto& c : prefix) {
    if (c.kind == PromptChunk::Kind::Image) {
      key += "<image>";
      continue;
    }
    for (int32_t t : c.tokens) key += fmt::format("{},", t);
    key += ';';
  }
  return key;
}

}  // namespace

struct Profiler::Impl {
  ProfilerSetup setup;
  std::shared_ptr<const LlamaModel> model;
  std::shared_ptr<const ClipVisionModel> clip;
  std::optional<Tokenizer> tokenizer;
  ModelIdentity identity;
  // Per task, prepared once: its answer forms' tokens and its prompt's chunks.
  struct TaskPrompt {
    LabelForms forms;
    std::vector<PromptChunk> chunks;
  };
  std::map<std::string, TaskPrompt, std::less<>> prompts;
  std::unique_ptr<DecoderSession> session;

  // The decoded prefix currently in the session (see prefix_key) and the image it was built from.
  std::string cached_key;
  int64_t cached_n_past = -1;
  std::string image_path_loaded;
  ImageRGB8 image;

  const TaskDefinition& task(std::string_view id) const { return find_task(setup.tasks, id); }

  const ImageRGB8& load_image(const std::filesystem::path& path) {
    if (image_path_loaded != path.string()) {
      image = decode_image_file(path);
      image_path_loaded = path.string();
    }
    return image;
  }

  // Puts prefix + image in the session (reusing what is there when the key matches) and returns the
  // final chunk's tokens.
  std::span<const int32_t> prepare(const ManifestRecord& r, const TaskDefinition& t, const std::vector<PromptChunk>& chunks) {
    if (chunks.empty() || chunks.back().kind != PromptChunk::Kind::Text)
      fail("task '{}': the prompt must end with text after the image (the question)", t.id);
    const std::span<const PromptChunk> prefix(chunks.data(), chunks.size() - 1);
    const ImageRGB8& full = load_image(r.image);
    const PixelRect rect = task_crop_rect(t, r.box, full.width, full.height);
    const std::string key = prefix_key(r, rect, prefix);
    if (key == cached_key && cached_n_past >= 0) {
      session->truncate(cached_n_past);
      return chunks.back().tokens;
    }
    cached_key.clear();
    session->truncate(0);
    std::optional<ImageEmbedding> embedding;
    EvalRequest none;
    none.logits = LogitsFor::None;
    for (const auto& c : prefix) {
      if (c.kind == PromptChunk::Kind::Text) {
        session->eval_tokens(c.tokens, none);
        continue;
      }
      if (!embedding) {
        embedding = embed_image(*clip, crop_to_rect(full, rect), setup.image_options, session->pool());
      }
      session->eval_embeddings(embedding->rows, embedding->n_rows, none);
    }
    cached_key = key;
    cached_n_past = session->n_past();
    return chunks.back().tokens;
  }

  SampleResult score(const ManifestRecord& r, int64_t index) {
    const TaskDefinition& t = task(r.task);
    const int label = t.label_index(r.label);
    if (label < 0) fail("record '{}' (line {}): label '{}' is not one of task '{}''s labels", r.id, r.line, r.label, t.id);
    const TaskPrompt& prompt = prompts.at(t.id);
    const LabelForms& f = prompt.forms;
    const int L = model->n_layer();
    const size_t n_labels = t.labels.size();

    const std::span<const int32_t> question = prepare(r, t, prompt.chunks);

    SampleResult s;
    s.index = index;
    s.id = r.id;
    s.task = t.id;
    s.split = r.split;
    s.label = label;
    s.predicted.assign(static_cast<size_t>(L), -1);
    const auto set_probs = [&](int layer, std::span<const float> form_scores) {
      const auto p = label_probabilities(f, form_scores);
      std::copy(p.begin(), p.end(), s.label_probs.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(layer) * n_labels));
      s.predicted[static_cast<size_t>(layer)] = argmax_label(p);
    };

    if (t.scoring == ScoringMode::FirstToken) {
      // The lens restricted to the forms' first tokens: len(forms) rows of the output matrix, not n_vocab.
      const auto lens = session->eval_tokens_all_layers(question, f.first_tokens);
      const size_t nf = f.first_tokens.size();
      s.label_probs.resize(static_cast<size_t>(L) * n_labels);
      for (int l = 0; l < L; ++l) set_probs(l, std::span<const float>(lens).subspan(static_cast<size_t>(l) * nf, nf));
      return s;
    }

    const auto V = static_cast<size_t>(model->n_vocab());
    const auto first = session->eval_tokens_all_layers(question);  // [L][V] at the answer position
    const int64_t answer_pos = session->n_past();
    const auto row = [&](const std::vector<float>& lens, int l) {
      return std::span<const float>(lens).subspan(static_cast<size_t>(l) * V, V);
    };

    if (t.scoring == ScoringMode::Sequence) {
      // Teacher forcing: each form's tokens are fed one by one; every block's lens scores the next token.
      // Every exit shares these positions: blocks below l do not depend on the blocks above it.
      const size_t nf = f.tokens.size();
      std::vector<float> scores(static_cast<size_t>(L) * nf, 0.0f);
      for (size_t form = 0; form < nf; ++form) {
        const auto& toks = f.tokens[form];
        for (int l = 0; l < L; ++l) scores[static_cast<size_t>(l) * nf + form] = token_log_prob(row(first, l), toks[0]);
        for (size_t j = 1; j < toks.size(); ++j) {
          const auto lens = session->eval_tokens_all_layers(std::span<const int32_t>(&toks[j - 1], 1));
          for (int l = 0; l < L; ++l) scores[static_cast<size_t>(l) * nf + form] += token_log_prob(row(lens, l), toks[j]);
        }
        session->truncate(answer_pos);
      }
      s.label_probs.resize(static_cast<size_t>(L) * n_labels);
      for (int l = 0; l < L; ++l) set_probs(l, std::span<const float>(scores).subspan(static_cast<size_t>(l) * nf, nf));
      return s;
    }

    // Generate: a greedy answer per exit layer, every continued token running only that many blocks.
    for (int l = 0; l < L; ++l) {
      std::vector<int32_t> answer{argmax_token(row(first, l))};
      EvalRequest at_exit;
      at_exit.exit_layer = l + 1;
      while (static_cast<int>(answer.size()) < t.max_answer_tokens && answer.back() != tokenizer->eos_id()) {
        const auto logits = session->eval_tokens(std::span<const int32_t>(&answer.back(), 1), at_exit);
        answer.push_back(argmax_token(logits));
      }
      if (answer.back() == tokenizer->eos_id()) answer.pop_back();
      s.predicted[static_cast<size_t>(l)] = match_generated_answer(t, tokenizer->decode(answer));
      session->truncate(answer_pos);
    }
    return s;
  }
};

Profiler::Profiler(ProfilerSetup setup) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.setup = std::move(setup);
  if (m.setup.tasks.empty()) fail("profiling needs at least one task definition");
  m.model = LlamaModel::load(m.setup.model_path);
  if (m.setup.mmproj_path.empty()) fail("profiling a VLM needs its mmproj file (--mmproj)");
  m.clip = ClipVisionModel::load(m.setup.mmproj_path, m.setup.vision_precision);
  check_vision_fits_text(*m.clip, *m.model);
  m.tokenizer = Tokenizer::from_gguf(m.model->file());
  for (const auto& t : m.setup.tasks)
    m.prompts.emplace(t.id, Impl::TaskPrompt{tokenize_labels(t, *m.tokenizer),
                                             tokenize_prompt(*m.tokenizer, apply_prompt_template(m.setup.prompt_template,
                                                                                                 t.question, true))});

  m.identity = identify_model_files(m.setup.model_path, *m.model, m.setup.mmproj_path);

  SessionOptions so;
  so.n_ctx = m.setup.n_ctx > 0 ? m.setup.n_ctx : 4096;
  so.n_threads = m.setup.n_threads;
  m.session = std::make_unique<DecoderSession>(m.model, so);
}

Profiler::~Profiler() = default;

const ModelIdentity& Profiler::identity() const { return impl_->identity; }
int Profiler::n_layers() const { return impl_->model->n_layer(); }

Profile Profiler::empty_profile(const Manifest& manifest) const {
  Profile p;
  p.model = impl_->identity;
  p.manifest_path = manifest.path.string();
  p.manifest_sha256 = manifest_digest(manifest);
  p.prompt_template = std::string(prompt_template_name(impl_->setup.prompt_template));
  p.n_layers = n_layers();
  p.records_total = static_cast<int64_t>(manifest.records.size());
  std::set<std::string, std::less<>> used;
  for (const auto& r : manifest.records) used.insert(r.task);
  for (const auto& t : impl_->setup.tasks) {
    if (!used.contains(t.id)) continue;
    ProfileTask pt;
    pt.id = t.id;
    pt.labels = t.label_names();
    pt.scoring = std::string(scoring_mode_name(t.scoring));
    p.tasks.push_back(std::move(pt));
  }
  for (const auto& id : used) (void)impl_->task(id);  // every task the manifest names must be defined
  return p;
}

SampleResult Profiler::profile_record(const ManifestRecord& record, int64_t index) {
  try {
    return impl_->score(record, index);
  } catch (const ProfileInterrupted&) {
    throw;
  } catch (const Error& e) {
    // Whatever failed, the session may hold a half-evaluated question: start the next record afresh.
    impl_->cached_key.clear();
    impl_->cached_n_past = -1;
    fail("record '{}' (manifest line {}): {}", record.id, record.line, e.what());
  }
}

namespace {

// A checkpoint must describe the same run: everything but the samples (and latency, measured later).
void check_resumable(const Profile& cp, const Profile& fresh, const std::filesystem::path& path) {
  const auto differs = [&](const char* what) {
    fail("{}: the checkpoint was made with a different {}; remove it or run without --resume", path.string(), what);
  };
  if (cp.model.model_sha256 != fresh.model.model_sha256 || cp.model.mmproj_sha256 != fresh.model.mmproj_sha256)
    differs("model or mmproj file");
  if (cp.manifest_sha256 != fresh.manifest_sha256) differs("manifest");
  if (cp.prompt_template != fresh.prompt_template) differs("prompt template");
  if (cp.tasks != fresh.tasks) differs("task definition set");
  if (cp.shards != fresh.shards) differs("shard");
  if (cp.n_layers != fresh.n_layers) differs("layer count");
}

void sort_samples(Profile& p) {
  std::sort(p.samples.begin(), p.samples.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
}

}  // namespace

Profile Profiler::run(const Manifest& manifest, const ProfileRunOptions& o) {
  if (o.shard.count < 1 || o.shard.index < 0 || o.shard.index >= o.shard.count)
    fail("shard {}/{} is not valid: use I/N with 0 <= I < N", o.shard.index, o.shard.count);
  Profile p = empty_profile(manifest);
  p.shards = {o.shard};

  std::set<int64_t> done;
  if (o.resume && !o.checkpoint.empty() && std::filesystem::exists(o.checkpoint)) {
    Profile cp = load_profile(o.checkpoint.string());
    check_resumable(cp, p, o.checkpoint);
    for (const auto& s : cp.samples) done.insert(s.index);
    p.samples = std::move(cp.samples);
  }

  std::vector<int64_t> todo;
  const int64_t in_shard = records_in_shard(static_cast<int64_t>(manifest.records.size()), o.shard, o.limit);
  for (int64_t k = 0; k < in_shard; ++k) {
    const int64_t i = o.shard.index + k * o.shard.count;
    if (!done.contains(i)) todo.push_back(i);
  }

  using clock = std::chrono::steady_clock;
  auto last_checkpoint = clock::now();
  const auto write_checkpoint = [&] {
    if (o.checkpoint.empty()) return;
    Profile copy = p;
    sort_samples(copy);
    save_profile(o.checkpoint.string(), copy);
    last_checkpoint = clock::now();
  };
  // Resumed samples count as done, so that the rate and ETA describe what is left.
  if (o.progress != nullptr) o.progress->set(in_shard - static_cast<int64_t>(todo.size()));
  for (int64_t i : todo) {
    if (o.stop != nullptr && o.stop->load()) {
      write_checkpoint();
      throw ProfileInterrupted(fmt::format("interrupted after {} of {} records; {} resumes with --resume",
                                           p.samples.size(), in_shard, o.checkpoint.empty() ? std::string("nothing") : o.checkpoint.string()));
    }
    try {
      p.samples.push_back(profile_record(manifest.records[static_cast<size_t>(i)], i));
    } catch (const Error& e) {
      // Keep what is done: a bad record found after hours of profiling must not cost those hours.
      if (o.checkpoint.empty()) throw;
      write_checkpoint();
      fail("{}\n{} holds the {} samples profiled so far; fix the record's file and rerun with --resume", e.what(),
           o.checkpoint.string(), p.samples.size());
    }
    if (o.progress != nullptr) o.progress->advance();
    if (std::chrono::duration<double>(clock::now() - last_checkpoint).count() >= o.checkpoint_interval_s) write_checkpoint();
  }
  sort_samples(p);
  return p;
}

std::vector<LayerLatency> Profiler::measure_latency(const ManifestRecord& record, ExitLatencyOptions options,
                                                   Progress* progress) {
  Impl& m = *impl_;
  const TaskDefinition& task = m.task(record.task);
  const ImageRGB8 view = crop_for_task(task, record.box, m.load_image(record.image));
  const VisionLatency vision = measure_vision_latency(*m.clip, view, m.setup.image_options, options.repeats, m.session->pool());
  options.vision_ms = vision.median_ms;
  options.images = {&vision.embedding};
  options.chunks = m.prompts.at(task.id).chunks;
  std::vector<LayerLatency> out;
  for (const auto& row : measure_exit_latency(m.model, options, progress))
    out.push_back({row.exit_layer, row.vision_ms, row.prefill_ms, row.decode_ms});
  return out;
}

int64_t records_in_shard(int64_t n_records, const ShardSpec& shard, int64_t limit) {
  const int64_t n = shard.index < n_records ? (n_records - shard.index + shard.count - 1) / shard.count : 0;
  return limit > 0 ? std::min(n, limit) : n;
}

std::string manifest_digest(const Manifest& manifest) {
  // Image paths relative to the manifest's folder: the same dataset copied elsewhere (another machine of a
  // sharded run) has the same digest.
  const auto base = std::filesystem::weakly_canonical(std::filesystem::absolute(manifest.path).parent_path());
  std::string canon;
  for (const auto& r : manifest.records) {
    const auto image = std::filesystem::weakly_canonical(std::filesystem::absolute(r.image)).lexically_relative(base);
    canon += fmt::format("{}\t{}\t", r.id, image.generic_string());
    if (r.box) canon += fmt::format("{},{},{},{}", r.box->x, r.box->y, r.box->width, r.box->height);
    canon += fmt::format("\t{}\t{}\t{}\n", r.task, r.label, split_name(r.split));
  }
  return sha256_hex(canon);
}

}  // namespace navee
