// The llama forward pass, straight-line like the equations:
//   h = x + Wo · Attn(rope(Wq·n(x)), rope(Wk·n(x)), Wv·n(x));   x' = h + Wdown · (silu(Wgate·n(h)) * Wup·n(h))
// with n = RMSNorm, over blocks 0..K-1, then logits = Wout · n(x_K).

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/core/mapped_file.hpp>
#include <navee/kernels/ops.hpp>
#include <navee/model/decoder_session.hpp>

#include <algorithm>
#include <cmath>

namespace navee {

namespace {

void ensure(std::vector<float>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// W · x. LlamaCpp numerics sum F16 products in llama.cpp's order (tinyBLAS); the rest is shared.
void product(Numerics numerics, const WeightMatrix& w, const float* x, int64_t n, float* out, int64_t out_stride,
             ThreadPool& pool) {
  if (numerics == Numerics::LlamaCpp && w.type == DType::F16 && w.cols % 16 == 0) {
    matmul_f16_llamacpp(w, x, n, out, out_stride, pool);
  } else {
    matmul(w, x, n, out, out_stride, pool);
  }
}

void store_f16(const float* x, int64_t n, uint16_t* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = f32_to_f16(x[i]);
}

}  // namespace

DecoderSession::DecoderSession(std::shared_ptr<const LlamaModel> model, const SessionOptions& options)
    : model_(std::move(model)), pool_(options.n_threads), numerics_(options.numerics) {
  const auto& hp = model_->hparams();
  max_depth_ = options.max_depth == 0 ? hp.n_layer : options.max_depth;
  if (max_depth_ < 1 || max_depth_ > hp.n_layer)
    fail("max_depth {} is out of range: the model has {} blocks (use 1 .. {})", options.max_depth, hp.n_layer,
         hp.n_layer);
  n_ctx_ = options.n_ctx > 0 ? options.n_ctx : std::min<int64_t>(hp.n_ctx_train, 4096);
  const size_t kv_dim = static_cast<size_t>(hp.n_head_kv) * static_cast<size_t>(hp.head_dim);
  // DeepSeekMoE models keep a cache of their own (decoder_session_deepseek.cpp).
  if (hp.deepseek) allocate_deepseek_cache();
  for (int l = 0; l < (hp.deepseek ? 0 : max_depth_); ++l) {
    k_cache_.emplace_back(new uint16_t[static_cast<size_t>(n_ctx_) * kv_dim]);
    v_cache_.emplace_back(new uint16_t[static_cast<size_t>(n_ctx_) * kv_dim]);
  }
  kv_len_.assign(static_cast<size_t>(max_depth_), 0);
  if (options.prefetch_depth < -1 || options.prefetch_depth > max_depth_)
    fail("prefetch_depth {} is out of range: use -1 (max_depth), or 0 .. {}", options.prefetch_depth, max_depth_);
  prefetch_weights(options.prefetch_depth < 0 ? max_depth_ : options.prefetch_depth);
}

void DecoderSession::prefetch_weights(int depth) const {
  // The blocks this session will run, and the head; token_embd is read a row per token, so left to faults.
  prefetch_pages(model_->head_bytes());
  for (int l = 0; l < depth; ++l)
    for (const auto bytes : model_->block_bytes(l)) prefetch_pages(bytes);
}

uint64_t DecoderSession::kv_cache_bytes() const {
  const auto& hp = model_->hparams();
  if (hp.deepseek) return deepseek_cache_bytes();
  return uint64_t{2} * sizeof(uint16_t) * static_cast<uint64_t>(max_depth_) * static_cast<uint64_t>(n_ctx_) *
         static_cast<uint64_t>(hp.n_head_kv) * static_cast<uint64_t>(hp.head_dim);
}

int DecoderSession::cached_depth() const {
  int d = 0;
  while (d < max_depth_ && kv_len_[static_cast<size_t>(d)] == n_past_) ++d;
  return d;
}

void DecoderSession::check_room(int64_t n, int exit_layer) const {
  if (exit_layer < 1 || exit_layer > max_depth_)
    fail("exit layer {} is out of range: this session runs 1 .. {} blocks (the model has {})", exit_layer, max_depth_,
         model_->n_layer());
  if (n <= 0) fail("nothing to evaluate: the batch is empty");
  if (n_past_ + n > n_ctx_)
    fail("context full: {} positions cached + {} new exceed n_ctx {}", n_past_, n, n_ctx_);
  const int depth = cached_depth();
  if (exit_layer > depth)
    fail("exit layer {} needs KV cache of blocks 0..{} for all {} earlier positions, but they were run only {} "
         "blocks deep (run the prefix at least as deep as the deepest exit that follows it)",
         exit_layer, exit_layer - 1, n_past_, depth);
}

void DecoderSession::truncate(int64_t n) {
  if (n < 0 || n > n_past_) fail("truncate({}) outside 0 .. {} cached positions", n, n_past_);
  n_past_ = n;
  for (auto& len : kv_len_) len = std::min(len, n);
}

std::vector<float> DecoderSession::embed(std::span<const int32_t> tokens) const {
  const auto& embd = model_->token_embd();
  const int64_t n_embd = model_->n_embd();
  std::vector<float> x(tokens.size() * static_cast<size_t>(n_embd));
  for (size_t i = 0; i < tokens.size(); ++i) {
    if (tokens[i] < 0 || tokens[i] >= model_->n_vocab())
      fail("token id {} at batch index {} is outside the vocabulary (0 .. {})", tokens[i], i, model_->n_vocab() - 1);
    weight_row(embd, tokens[i], x.data() + i * static_cast<size_t>(n_embd));
  }
  return x;
}

std::vector<float> DecoderSession::input_rows(std::span<const float> rows, int64_t n_rows) const {
  const int64_t n_embd = model_->n_embd();
  if (n_rows < 0 || static_cast<int64_t>(rows.size()) != n_rows * n_embd)
    fail("embedding input holds {} floats; expected {} rows x n_embd {}", rows.size(), n_rows, n_embd);
  return {rows.begin(), rows.end()};
}

std::vector<float> DecoderSession::eval_tokens(std::span<const int32_t> tokens, const EvalRequest& request) {
  return forward(embed(tokens), static_cast<int64_t>(tokens.size()), request);
}

std::vector<float> DecoderSession::eval_embeddings(std::span<const float> rows, int64_t n_rows,
                                                   const EvalRequest& request) {
  return forward(input_rows(rows, n_rows), n_rows, request);
}

std::vector<float> DecoderSession::forward(std::vector<float> x, int64_t n, const EvalRequest& request) {
  const int exit_layer = request.exit_layer == 0 ? max_depth_ : request.exit_layer;
  check_room(n, exit_layer);
  const int64_t pos0 = n_past_;
  std::vector<float> out = run_blocks(std::move(x), n, pos0, 0, exit_layer, request);
  n_past_ = pos0 + n;
  return out;
}

std::vector<float> DecoderSession::deepen(int64_t pos0, std::span<const float> residual, int64_t n_rows,
                                          int from_depth, int to_depth, const EvalRequest& request) {
  if (from_depth < 1 || to_depth <= from_depth || to_depth > max_depth_)
    fail("deepen from {} to {} blocks: expected 1 <= from < to <= {} (this session's depth)", from_depth, to_depth,
         max_depth_);
  if (n_rows <= 0 || pos0 < 0 || pos0 + n_rows > n_past_)
    fail("deepen positions {} .. {} are not cached (0 .. {})", pos0, pos0 + n_rows - 1, n_past_ - 1);
  for (int l = from_depth; l < to_depth; ++l)
    if (kv_len_[static_cast<size_t>(l)] < pos0)
      fail("deepen positions {} .. {} through block {}: it holds KV rows for only {} earlier positions (deepen the "
           "earlier positions first)",
           pos0, pos0 + n_rows - 1, l, kv_len_[static_cast<size_t>(l)]);
  return run_blocks(input_rows(residual, n_rows), n_rows, pos0, from_depth, to_depth, request);
}

std::vector<float> DecoderSession::run_blocks(std::vector<float> x, int64_t n, int64_t pos0, int from, int to,
                                              const EvalRequest& request) {
  const int64_t n_embd = model_->n_embd();
  for (int l = from; l < to; ++l) {
    run_block(l, x, n, pos0);
    if (request.observer != nullptr && *request.observer)
      (*request.observer)(l, std::span<const float>(x.data(), static_cast<size_t>(n * n_embd)), n);
  }
  if (request.residual_out != nullptr) *request.residual_out = x;
  switch (request.logits) {
    case LogitsFor::None: return {};
    case LogitsFor::Last:
      return head(std::span<const float>(x).subspan(static_cast<size_t>((n - 1) * n_embd), static_cast<size_t>(n_embd)),
                  1);
    case LogitsFor::All: return head(x, n);
  }
  return {};
}

void DecoderSession::run_block(int layer, std::vector<float>& x, int64_t n, int64_t pos0) {
  const auto& hp = model_->hparams();
  if (hp.deepseek) return run_deepseek_block(layer, x, n, pos0);  // decoder_session_deepseek.cpp
  const LlamaBlock& b = model_->block(layer);
  const int64_t n_embd = hp.n_embd;
  const int64_t q_dim = int64_t{hp.n_head} * hp.head_dim;
  const int64_t kv_dim = int64_t{hp.n_head_kv} * hp.head_dim;
  const auto un = static_cast<size_t>(n);
  ensure(xn_, un * static_cast<size_t>(n_embd));
  ensure(q_, un * static_cast<size_t>(q_dim));
  ensure(attn_, un * static_cast<size_t>(q_dim));
  ensure(gate_, un * static_cast<size_t>(hp.n_ff));
  ensure(up_, un * static_cast<size_t>(hp.n_ff));
  ensure(k_new_, un * static_cast<size_t>(kv_dim));
  ensure(v_new_, un * static_cast<size_t>(kv_dim));

  // Attention. K and V are computed in f32, then stored into this block's f16 cache rows.
  for (int64_t t = 0; t < n; ++t)
    rms_norm(x.data() + t * n_embd, b.attn_norm.data, n_embd, hp.rms_eps, xn_.data() + t * n_embd);
  product(numerics_, b.wq, xn_.data(), n, q_.data(), q_dim, pool_);
  product(numerics_, b.wk, xn_.data(), n, k_new_.data(), kv_dim, pool_);
  product(numerics_, b.wv, xn_.data(), n, v_new_.data(), kv_dim, pool_);
  for (int64_t t = 0; t < n; ++t) {
    rope(q_.data() + t * q_dim, hp.n_head, hp.head_dim, pos0 + t, hp.rope);
    rope(k_new_.data() + t * kv_dim, hp.n_head_kv, hp.head_dim, pos0 + t, hp.rope);
  }
  // llama.cpp keeps its KV cache in f16, and so does this one: half the memory of f32, and rounding the
  // rows as it does keeps near-tied logits ordered as they are there.
  store_f16(k_new_.data(), n * kv_dim, k_cache_[static_cast<size_t>(layer)].get() + pos0 * kv_dim);
  store_f16(v_new_.data(), n * kv_dim, v_cache_[static_cast<size_t>(layer)].get() + pos0 * kv_dim);
  kv_len_[static_cast<size_t>(layer)] = pos0 + n;
  run_attention(layer, n, pos0);
  // Wo · attn, added to the residual.
  product(numerics_, b.wo, attn_.data(), n, xn_.data(), n_embd, pool_);
  add(x.data(), xn_.data(), n * n_embd, x.data());

  // Feed-forward (SwiGLU).
  for (int64_t t = 0; t < n; ++t)
    rms_norm(x.data() + t * n_embd, b.ffn_norm.data, n_embd, hp.rms_eps, xn_.data() + t * n_embd);
  product(numerics_, b.w_gate, xn_.data(), n, gate_.data(), hp.n_ff, pool_);
  product(numerics_, b.w_up, xn_.data(), n, up_.data(), hp.n_ff, pool_);
  if (numerics_ == Numerics::LlamaCpp) {
    swiglu_llamacpp(gate_.data(), up_.data(), n * hp.n_ff, gate_.data());
  } else {
    swiglu(gate_.data(), up_.data(), n * hp.n_ff, gate_.data());
  }
  product(numerics_, b.w_down, gate_.data(), n, xn_.data(), n_embd, pool_);
  add(x.data(), xn_.data(), n * n_embd, x.data());
}

void DecoderSession::run_attention(int layer, int64_t n, int64_t pos0) {
  const auto& hp = model_->hparams();
  const uint16_t* k = k_cache_[static_cast<size_t>(layer)].get();
  const uint16_t* v = v_cache_[static_cast<size_t>(layer)].get();
  AttentionShape shape;
  shape.n_heads = hp.n_head;
  shape.n_kv_heads = hp.n_head_kv;
  shape.head_dim = hp.head_dim;
  shape.scale = 1.0f / std::sqrt(static_cast<float>(hp.head_dim));
  if (numerics_ == Numerics::Exact) {
    shape.n_q = n;
    shape.pos0 = pos0;
    shape.n_kv = pos0 + n;
    attention(q_.data(), k, v, attn_.data(), shape, pool_);
    return;
  }
  // llama.cpp splits a batch into ubatches of n_ubatch (default 512) rows and picks its attention
  // algorithm per ubatch by the ubatch's size; the rest of a block is row-wise, so splitting only the
  // attention call reproduces it.
  constexpr int64_t kUbatch = 512;
  const int64_t q_dim = int64_t{hp.n_head} * hp.head_dim;
  for (int64_t b = 0; b < n; b += kUbatch) {
    shape.n_q = std::min(kUbatch, n - b);
    shape.pos0 = pos0 + b;
    shape.n_kv = shape.pos0 + shape.n_q;
    attention_llamacpp(q_.data() + b * q_dim, k, v, attn_.data() + b * q_dim, shape, pool_);
  }
}

std::vector<float> DecoderSession::head(std::span<const float> residual, int64_t n_rows,
                                        std::span<const int32_t> token_ids) {
  const int64_t n_embd = model_->n_embd();
  if (static_cast<int64_t>(residual.size()) != n_rows * n_embd)
    fail("head input holds {} floats; expected {} rows x n_embd {}", residual.size(), n_rows, n_embd);
  std::vector<float> normed(residual.size());
  for (int64_t t = 0; t < n_rows; ++t)
    rms_norm(residual.data() + t * n_embd, model_->output_norm().data, n_embd, model_->hparams().rms_eps,
             normed.data() + t * n_embd);
  if (token_ids.empty()) {
    std::vector<float> logits(static_cast<size_t>(n_rows * model_->n_vocab()));
    product(numerics_, model_->output(), normed.data(), n_rows, logits.data(), model_->n_vocab(), pool_);
    return logits;
  }
  for (size_t i = 0; i < token_ids.size(); ++i)
    if (token_ids[i] < 0 || token_ids[i] >= model_->n_vocab())
      fail("lens token id {} (index {}) is outside the vocabulary (0 .. {})", token_ids[i], i, model_->n_vocab() - 1);
  const auto n_cols = static_cast<int64_t>(token_ids.size());
  std::vector<float> logits(static_cast<size_t>(n_rows * n_cols));
  matmul_rows(model_->output(), token_ids, normed.data(), n_rows, logits.data(), n_cols, pool_);
  return logits;
}

std::vector<float> DecoderSession::all_layers(std::vector<float> x, int64_t n, std::span<const int32_t> token_ids) {
  const int64_t n_embd = model_->n_embd();
  const int64_t n_cols = token_ids.empty() ? model_->n_vocab() : static_cast<int64_t>(token_ids.size());
  std::vector<float> out(static_cast<size_t>(max_depth_ * n_cols));
  // Only the last position's residual goes through the head: the lens costs n_cols rows per layer.
  const LayerObserver lens = [&](int layer, std::span<const float> residual, int64_t rows) {
    const auto last = residual.subspan(static_cast<size_t>((rows - 1) * n_embd), static_cast<size_t>(n_embd));
    const auto logits = head(last, 1, token_ids);
    std::copy(logits.begin(), logits.end(), out.begin() + layer * n_cols);
  };
  EvalRequest req;
  req.exit_layer = max_depth_;
  req.logits = LogitsFor::None;
  req.observer = &lens;
  forward(std::move(x), n, req);
  return out;
}

std::vector<float> DecoderSession::eval_tokens_all_layers(std::span<const int32_t> tokens,
                                                          std::span<const int32_t> token_ids) {
  return all_layers(embed(tokens), static_cast<int64_t>(tokens.size()), token_ids);
}

std::vector<float> DecoderSession::eval_embeddings_all_layers(std::span<const float> rows, int64_t n_rows,
                                                              std::span<const int32_t> token_ids) {
  return all_layers(input_rows(rows, n_rows), n_rows, token_ids);
}

}  // namespace navee
