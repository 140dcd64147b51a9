#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/quant.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/random_llama.hpp>

#include <fmt/format.h>

#include <cmath>
#include <vector>

namespace navee {

namespace {

constexpr uint64_t kGolden = 0x9E3779B97F4A7C15ull;

// splitmix64: tiny, seedable, and the same on every platform (std:: distributions are not). Its state
// advances by a constant per draw, so any position of the stream can be reached directly: rows are
// generated in parallel and the file stays identical to a sequential pass, whatever the thread count.
struct Rng {
  uint64_t state;
  static Rng at(uint64_t seed, uint64_t draws_before) { return Rng{seed + draws_before * kGolden}; }
  uint64_t next() {
    uint64_t z = (state += kGolden);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [-1, 1): a cheap symmetric distribution; the scale sets the variance.
  float symmetric() { return static_cast<float>(static_cast<double>(next() >> 11) * 0x1.0p-52 - 1.0); }
};

uint64_t tensor_seed(uint64_t seed, const std::string& name) {
  uint64_t h = seed ^ 0xcbf29ce484222325ull;
  for (char c : name) h = (h ^ static_cast<uint8_t>(c)) * 0x100000001b3ull;
  return h;
}

class ModelBuilder {
 public:
  explicit ModelBuilder(const RandomLlamaSpec& spec) : spec_(spec) {}

  // A [rows x cols] weight with entries uniform in [-a, a], a = sqrt(3 / cols): unit-variance outputs
  // for unit-variance inputs, so activations stay in range through many blocks. The data is generated
  // and quantized while the file is written (one tensor in memory at a time), rows spread over the pool.
  void matrix(const std::string& name, int64_t cols, int64_t rows, DType type) {
    const auto& info = dtype_info(type);
    if (cols % info.block_elems != 0)
      fail("random model '{}': tensor '{}' has {} columns, not a multiple of {}'s block of {}", spec_.name, name, cols,
           info.name, info.block_elems);
    if (!has_quantizer(type)) fail("random model '{}': no quantizer for type {}", spec_.name, info.name);
    const uint64_t seed = tensor_seed(spec_.seed, name);
    const float a = std::sqrt(3.0f / static_cast<float>(cols));
    const size_t row_bytes = dtype_row_bytes(type, cols);
    ++n_sources_;
    writer_.add_tensor_source(name, {cols, rows}, type, [this, seed, a, cols, rows, row_bytes, type](std::span<std::byte> dst) {
      pool_.parallel_for(rows, 16, [&](int64_t begin, int64_t end) {
        std::vector<float> row(static_cast<size_t>(cols));
        for (int64_t r = begin; r < end; ++r) {
          Rng rng = Rng::at(seed, static_cast<uint64_t>(r) * static_cast<uint64_t>(cols));
          for (auto& v : row) v = a * rng.symmetric();
          quantize_row(type, row.data(), dst.data() + static_cast<size_t>(r) * row_bytes, cols);
        }
      });
      if (progress_ != nullptr) progress_->advance();
    });
  }

  // Norm scales near 1 (as trained models have), f32.
  void norm(const std::string& name, int64_t n) {
    Rng rng{tensor_seed(spec_.seed, name)};
    std::vector<float> v(static_cast<size_t>(n));
    for (auto& x : v) x = 1.0f + 0.1f * rng.symmetric();
    writer_.add_tensor(name, {n}, DType::F32, std::as_bytes(std::span<const float>(v)));
  }

  gguf::Writer& writer() { return writer_; }
  int64_t n_sources() const { return n_sources_; }
  void set_progress(Progress* p) { progress_ = p; }

 private:
  const RandomLlamaSpec& spec_;
  gguf::Writer writer_;
  ThreadPool pool_{0};  // every core: generation is a one-off cost that the user waits for
  Progress* progress_ = nullptr;
  int64_t n_sources_ = 0;
};

}  // namespace

RandomLlamaSpec random_llama_preset(std::string_view name) {
  RandomLlamaSpec s;
  if (name == "tinyllama") {
    s.name = "TinyLlama-1.1B-shape";
    s.n_vocab = 32000, s.n_embd = 2048, s.n_layer = 22, s.n_head = 32, s.n_head_kv = 4, s.n_ff = 5632;
    s.n_ctx = 2048;
  } else if (name == "vicuna7b") {
    s.name = "Vicuna-7B-shape";
    s.n_vocab = 32000, s.n_embd = 4096, s.n_layer = 32, s.n_head = 32, s.n_head_kv = 32, s.n_ff = 11008;
    s.n_ctx = 4096;
  } else if (name != "tiny") {
    fail("unknown model shape '{}': expected tiny, tinyllama or vicuna7b", name);
  }
  return s;
}

void set_random_llama_type(RandomLlamaSpec& spec, std::string_view type) {
  if (type == "q4_k_m") {
    spec.type = DType::Q4_K;
    spec.mix_q6k = true;
    return;
  }
  const auto t = dtype_from_name(type);
  if (!t) fail("unknown weight type '{}' (ggml's names such as f16, q8_0, q4_k, or q4_k_m)", type);
  spec.type = *t;
  spec.mix_q6k = false;
}

std::string describe(const RandomLlamaSpec& s) {
  return fmt::format("{} {}{} ({} x {} blocks, {} heads / {} kv, n_ff {}, vocab {})", s.name, dtype_name(s.type),
                     s.mix_q6k ? "+q6_K mix" : "", s.n_embd, s.n_layer, s.n_head, s.n_head_kv, s.n_ff, s.n_vocab);
}

uint64_t write_random_llama(const std::filesystem::path& path, const RandomLlamaSpec& s) {
  if (s.n_head <= 0 || s.n_head_kv <= 0 || s.n_head % s.n_head_kv != 0 || s.n_embd % s.n_head != 0)
    fail("random model '{}': heads {} / kv heads {} do not divide n_embd {}", s.name, s.n_head, s.n_head_kv, s.n_embd);
  ModelBuilder b(s);
  auto& w = b.writer();
  w.set_string("general.architecture", "llama");
  w.set_string("general.name", s.name);
  w.set_u32("llama.context_length", static_cast<uint32_t>(s.n_ctx));
  w.set_u32("llama.embedding_length", static_cast<uint32_t>(s.n_embd));
  w.set_u32("llama.block_count", static_cast<uint32_t>(s.n_layer));
  w.set_u32("llama.feed_forward_length", static_cast<uint32_t>(s.n_ff));
  w.set_u32("llama.attention.head_count", static_cast<uint32_t>(s.n_head));
  w.set_u32("llama.attention.head_count_kv", static_cast<uint32_t>(s.n_head_kv));
  w.set_u32("llama.rope.dimension_count", static_cast<uint32_t>(s.n_embd / s.n_head));
  w.set_f32("llama.rope.freq_base", s.rope_freq_base);
  w.set_f32("llama.attention.layer_norm_rms_epsilon", s.rms_eps);
  w.set_u32("general.quantization_version", 2);

  const DType q6 = s.mix_q6k ? DType::Q6_K : s.type;
  const int64_t head_dim = s.n_embd / s.n_head;
  const int64_t kv_dim = head_dim * s.n_head_kv;
  b.matrix("token_embd.weight", s.n_embd, s.n_vocab, s.type);
  b.norm("output_norm.weight", s.n_embd);
  if (!s.tied_output) b.matrix("output.weight", s.n_embd, s.n_vocab, q6);
  for (int i = 0; i < s.n_layer; ++i) {
    const std::string p = fmt::format("blk.{}.", i);
    // llama.cpp's Q4_K_M keeps attn_v and ffn_down in Q6_K for part of the blocks; every other one here.
    const DType sensitive = (i % 2 == 0) ? q6 : s.type;
    b.norm(p + "attn_norm.weight", s.n_embd);
    b.matrix(p + "attn_q.weight", s.n_embd, s.n_embd, s.type);
    b.matrix(p + "attn_k.weight", s.n_embd, kv_dim, s.type);
    b.matrix(p + "attn_v.weight", s.n_embd, kv_dim, sensitive);
    b.matrix(p + "attn_output.weight", s.n_embd, s.n_embd, s.type);
    b.norm(p + "ffn_norm.weight", s.n_embd);
    b.matrix(p + "ffn_gate.weight", s.n_embd, s.n_ff, s.type);
    b.matrix(p + "ffn_up.weight", s.n_embd, s.n_ff, s.type);
    b.matrix(p + "ffn_down.weight", s.n_ff, s.n_embd, sensitive);
  }
  Progress progress(fmt::format("writing {}", path.filename().string()), b.n_sources(), "tensors");
  b.set_progress(&progress);
  w.write(path);
  progress.finish();
  return std::filesystem::file_size(path);
}

}  // namespace navee
