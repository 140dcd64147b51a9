#pragma once
// Deterministic random weights for generated GGUF models (random_llama, random_clip): a seeded,
// position-addressable generator and a builder that streams each tensor into a gguf::Writer.

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/quant.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/gguf/writer.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace navee::random_weights {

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

inline uint64_t tensor_seed(uint64_t seed, const std::string& name) {
  uint64_t h = seed ^ 0xcbf29ce484222325ull;
  for (char c : name) h = (h ^ static_cast<uint8_t>(c)) * 0x100000001b3ull;
  return h;
}

class ModelBuilder {
 public:
  ModelBuilder(std::string model_name, uint64_t seed) : name_(std::move(model_name)), seed_(seed) {}

  // A [rows x cols] weight with entries uniform in [-a, a], a = sqrt(3 / cols): unit-variance outputs
  // for unit-variance inputs, so activations stay in range through many blocks. The data is generated
  // and quantized while the file is written (one tensor in memory at a time), rows spread over the pool.
  // `ne` overrides the stored shape (same bytes: e.g. a conv kernel [14, 14, 3, n] made as [588, n]).
  void matrix(const std::string& name, int64_t cols, int64_t rows, DType type, std::vector<int64_t> ne = {}) {
    const auto& info = dtype_info(type);
    if (cols % info.block_elems != 0)
      fail("random model '{}': tensor '{}' has {} columns, not a multiple of {}'s block of {}", name_, name, cols,
           info.name, info.block_elems);
    if (!has_quantizer(type)) fail("random model '{}': no quantizer for type {}", name_, info.name);
    const uint64_t seed = tensor_seed(seed_, name);
    const float a = std::sqrt(3.0f / static_cast<float>(cols));
    const size_t row_bytes = dtype_row_bytes(type, cols);
    ++n_sources_;
    if (ne.empty()) ne = {cols, rows};
    writer_.add_tensor_source(name, std::move(ne), type, [this, seed, a, cols, rows, row_bytes, type](std::span<std::byte> dst) {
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
  void norm(const std::string& name, int64_t n) { vector(name, n, 1.0f, 0.1f); }
  // Biases and embeddings: centre + spread * uniform[-1, 1), f32.
  void vector(const std::string& name, int64_t n, float centre, float spread) {
    Rng rng{tensor_seed(seed_, name)};
    std::vector<float> v(static_cast<size_t>(n));
    for (auto& x : v) x = centre + spread * rng.symmetric();
    writer_.add_tensor(name, {n}, DType::F32, std::as_bytes(std::span<const float>(v)));
  }

  gguf::Writer& writer() { return writer_; }
  int64_t n_sources() const { return n_sources_; }
  void set_progress(Progress* p) { progress_ = p; }

 private:
  std::string name_;
  uint64_t seed_;
  gguf::Writer writer_;
  ThreadPool pool_{0};  // every core: generation is a one-off cost that the user waits for
  Progress* progress_ = nullptr;
  int64_t n_sources_ = 0;
};

}  // namespace navee::random_weights
