#pragma once
// A llama-family decoder's weights as views into the GGUF memory map.
//
// Loading validates every tensor's presence, type and shape but touches no weight data: a block's pages
// are read from disk only when a forward pass first runs that block, so exiting at K never reads blocks
// K and deeper.

#include <navee/kernels/matmul.hpp>
#include <navee/model/llama_hparams.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

// A 1-D f32 weight (norm scales). Points into the map when stored as F32; converted once otherwise.
struct NormWeight {
  const float* data = nullptr;
  std::vector<float> converted;
  int64_t n = 0;
};

struct LlamaBlock {
  NormWeight attn_norm;
  WeightMatrix wq, wk, wv, wo;  // attn_q [n_head*head_dim x n_embd], attn_k/v [n_head_kv*head_dim x n_embd]
  NormWeight ffn_norm;
  WeightMatrix w_gate, w_up;    // [n_ff x n_embd]
  WeightMatrix w_down;          // [n_embd x n_ff]
};

class LlamaModel {
 public:
  static std::shared_ptr<const LlamaModel> load(const std::filesystem::path& path);
  static std::shared_ptr<const LlamaModel> from_reader(std::shared_ptr<const gguf::Reader> file);

  const LlamaHparams& hparams() const { return hp_; }
  const gguf::Reader& file() const { return *file_; }
  std::shared_ptr<const gguf::Reader> file_ptr() const { return file_; }
  int n_layer() const { return hp_.n_layer; }
  int64_t n_embd() const { return hp_.n_embd; }
  int64_t n_vocab() const { return hp_.n_vocab; }

  const WeightMatrix& token_embd() const { return token_embd_; }
  const NormWeight& output_norm() const { return output_norm_; }
  // output.weight, or token_embd.weight when the file has no output.weight (tied head).
  const WeightMatrix& output() const { return output_; }
  bool tied_output() const { return tied_output_; }
  const LlamaBlock& block(int i) const { return blocks_.at(static_cast<size_t>(i)); }

  // The mapped bytes of block i's seven weight matrices (norm scales are tiny and left out), and of the
  // head's output matrix: what paging in a block, or checking that it is resident, covers.
  std::array<std::span<const std::byte>, 7> block_bytes(int i) const;
  std::span<const std::byte> head_bytes() const;

 private:
  LlamaModel() = default;
  std::shared_ptr<const gguf::Reader> file_;
  LlamaHparams hp_;
  WeightMatrix token_embd_;
  NormWeight output_norm_;
  WeightMatrix output_;
  bool tied_output_ = false;
  std::vector<LlamaBlock> blocks_;
};

}  // namespace navee
