#pragma once
// One sequence through a llama-family decoder, with native early exit.
//
// Exit at K (ARCHITECTURE.md): blocks 0..K-1 run, then the shared head (output_norm + output). Every
// position evaluated at exit K writes KV cache rows for blocks 0..K-1 only, so a later position can run
// at most as deep as every earlier position was cached: exactly the model truncated to K blocks.
// K is chosen per call; a call asking for more depth than the cache holds is refused with both numbers.
// truncate() rolls the sequence back (e.g. to a shared image prefix) so that several questions can each
// run at their own exit layer over one prefix.

#include <navee/core/thread_pool.hpp>
#include <navee/model/llama_model.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace navee {

// How the decoder rounds (docs/numerics.md). Exact: f32 throughout except where llama.cpp's formats
// force a rounding everyone shares (f16 KV cache rows, activations in the weight's vec_dot format).
// LlamaCpp: additionally round where llama.cpp's CPU backend does inside attention (its flash
// attention: f16 query and f16 V accumulator for ubatches under 64 rows, tiled f32 with its polynomial
// expf otherwise; ubatches of 512 rows), in SwiGLU (the same polynomial expf) and in the summation order
// of F16 products (llamafile tinyBLAS). About 1.5x slower on long prefills; reproduces llama.cpp's
// logits on ~2000-position LLaVA sequences within the F16 tolerance, where Exact sits 0.1-0.57 away.
enum class Numerics { Exact, LlamaCpp };

struct SessionOptions {
  int64_t n_ctx = 0;    // KV positions to hold; 0: min(context_length, 4096)
  int max_depth = 0;    // blocks to allocate cache for: the deepest exit in use; 0: all blocks
  int n_threads = 0;    // 0: hardware concurrency
  Numerics numerics = Numerics::Exact;
  // Blocks whose weights are paged in when the session opens; -1: all max_depth of them. The runtime
  // allocates cache for every block (confidence escalation may go to L) but pages in only what the
  // current scene's exits need, and pre-switches the rest when the map announces a deeper scene.
  int prefetch_depth = -1;
};

enum class LogitsFor { None, Last, All };

// Called after each block with that block's output residual rows [n_rows][n_embd] (before the final
// norm): golden `l_out_I` dumps and the profiling lens read it here.
using LayerObserver = std::function<void(int layer, std::span<const float> residual, int64_t n_rows)>;

struct EvalRequest {
  int exit_layer = 0;                   // blocks to run; 0: the session's max_depth
  LogitsFor logits = LogitsFor::Last;
  const LayerObserver* observer = nullptr;
  // Receives the residual rows after the last block run ([n][n_embd], before the final norm): what
  // deepen() continues from when a shallow answer is not confident enough.
  std::vector<float>* residual_out = nullptr;
};

class DecoderSession {
 public:
  DecoderSession(std::shared_ptr<const LlamaModel> model, const SessionOptions& options = {});

  const LlamaModel& model() const { return *model_; }
  int max_depth() const { return max_depth_; }
  int64_t n_ctx() const { return n_ctx_; }
  int64_t n_past() const { return n_past_; }
  Numerics numerics() const { return numerics_; }
  ThreadPool& pool() { return pool_; }
  // Bytes reserved for the KV cache (f16 K and V rows, n_ctx positions, max_depth blocks; DeepSeekMoE
  // models: their f32 cache); pages that were never written cost no resident memory.
  uint64_t kv_cache_bytes() const;
  // Deepest exit the next call may use: every cached position must have been run at least that deep.
  int cached_depth() const;

  // Appends tokens at positions n_past .. n_past+n-1 and returns logits:
  // LogitsFor::Last -> [n_vocab]; All -> [n][n_vocab]; None -> empty.
  std::vector<float> eval_tokens(std::span<const int32_t> tokens, const EvalRequest& request = {});
  // The same with input rows given as embeddings ([n_rows][n_embd]; image tokens arrive this way).
  std::vector<float> eval_embeddings(std::span<const float> rows, int64_t n_rows, const EvalRequest& request = {});

  // Drops positions >= n (n <= n_past).
  void truncate(int64_t n);

  // Runs blocks from_depth .. to_depth-1 over the cached positions [pos0, pos0 + n_rows), given their
  // residual after block from_depth-1 (an earlier call's residual_out): an evaluation continued deeper
  // without redoing the blocks already run. Each of those blocks must hold KV rows for at least the
  // positions before pos0 (deepen earlier segments first); its rows from pos0 on are rewritten and any
  // later ones dropped from it. The result is what a call at to_depth would have given, bit for bit:
  // the same blocks on the same inputs. request.exit_layer is ignored (to_depth is the exit).
  std::vector<float> deepen(int64_t pos0, std::span<const float> residual, int64_t n_rows, int from_depth,
                            int to_depth, const EvalRequest& request = {});

  // The shared head on residual rows [n_rows][n_embd] (the lens): full vocabulary when token_ids is
  // empty ([n_rows][n_vocab]), else only those rows of the output matrix ([n_rows][token_ids.size()]).
  std::vector<float> head(std::span<const float> residual, int64_t n_rows, std::span<const int32_t> token_ids = {});

  // The profiling pass: one forward over `tokens` (or embeddings) at full max_depth that returns the head
  // at the LAST position after every block: [max_depth][n_cols] with n_cols = n_vocab or token_ids.size().
  std::vector<float> eval_tokens_all_layers(std::span<const int32_t> tokens, std::span<const int32_t> token_ids = {});
  std::vector<float> eval_embeddings_all_layers(std::span<const float> rows, int64_t n_rows,
                                                std::span<const int32_t> token_ids = {});

 private:
  void prefetch_weights(int depth) const;
  std::vector<float> embed(std::span<const int32_t> tokens) const;
  std::vector<float> input_rows(std::span<const float> rows, int64_t n_rows) const;
  std::vector<float> forward(std::vector<float> x, int64_t n, const EvalRequest& request);
  std::vector<float> run_blocks(std::vector<float> x, int64_t n, int64_t pos0, int from, int to,
                                const EvalRequest& request);
  void run_block(int layer, std::vector<float>& x, int64_t n, int64_t pos0);
  // The same for a DeepSeekMoE model (LlamaHparams::deepseek set; decoder_session_deepseek.cpp).
  void run_deepseek_block(int layer, std::vector<float>& x, int64_t n, int64_t pos0);
  void allocate_deepseek_cache();
  uint64_t deepseek_cache_bytes() const;
  void run_attention(int layer, int64_t n, int64_t pos0);
  void check_room(int64_t n, int exit_layer) const;
  std::vector<float> all_layers(std::vector<float> x, int64_t n, std::span<const int32_t> token_ids);

  std::shared_ptr<const LlamaModel> model_;
  ThreadPool pool_;
  int max_depth_ = 0;
  int64_t n_ctx_ = 0;
  Numerics numerics_ = Numerics::Exact;
  int64_t n_past_ = 0;
  // Per block: K and V rows [n_ctx][n_head_kv * head_dim] as IEEE half bits (llama.cpp's cache type),
  // and how many positions are valid. Allocated uninitialised so that untouched pages cost no memory.
  std::vector<std::unique_ptr<uint16_t[]>> k_cache_, v_cache_;
  std::vector<int64_t> kv_len_;
  // DeepSeekMoE models instead: per block f32 rows, K [n_ctx][n_head_kv * head_dim] and V alike for MHA,
  // K [n_ctx][kv_lora + rope] (the normalised latent and the roped shared key) and no V for latent
  // attention. f32, because the expert router turns a 1-ulp f16 difference into another expert when two
  // scores are near-tied (golden/README: margins down to 2e-6); Numerics::LlamaCpp rounds the rows to f16.
  std::vector<std::unique_ptr<float[]>> ds_k_cache_, ds_v_cache_;
  // Scratch reused across calls (grown on demand).
  std::vector<float> xn_, q_, attn_, gate_, up_, k_new_, v_new_;
};

}  // namespace navee
