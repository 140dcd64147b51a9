// DeepSeekMoE feed-forward (reference: DeepSeek-VL2 modeling_deepseek.py MoEGate / DeepseekV2MoE):
//   s = softmax(W_gate x) in f32;  E = greedy top-k of s;  w_e = s_e (/ sum, if norm_topk_prob) * scale
//   y = sum_{e in E} w_e * down_e(silu(gate_e x) * up_e x)  +  down_sh(silu(gate_sh x) * up_sh x)

#include <navee/kernels/matmul.hpp>
#include <navee/kernels/ops.hpp>

#include "model/deepseek_forward.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace navee::deepseek {

namespace {

struct Route {
  int64_t token;
  float weight;
};

// One token's chosen experts and weights from its router logits (ties: the lower expert index first).
void route_token(const DeepseekHparams& ds, const DeepseekBlock& b, float* logits, std::vector<int>& order,
                 std::vector<std::vector<Route>>& by_expert, int64_t token) {
  const int n_expert = ds.n_expert;
  if (ds.gating == ExpertGating::Softmax) {
    softmax(logits, n_expert);
  } else {
    for (int e = 0; e < n_expert; ++e) logits[e] = 1.0f / (1.0f + std::exp(-logits[e]));
  }
  // The bias (noaux_tc routers) only picks the experts; their weights are the unbiased scores.
  const auto key = [&](int e) { return b.exp_probs_b.n > 0 ? logits[e] + b.exp_probs_b.data[e] : logits[e]; };
  std::iota(order.begin(), order.end(), 0);
  std::partial_sort(order.begin(), order.begin() + ds.n_expert_used, order.end(), [&](int x, int y) {
    const float kx = key(x), ky = key(y);
    return kx > ky || (kx == ky && x < y);
  });
  float sum = 0.0f;
  for (int k = 0; k < ds.n_expert_used; ++k) sum += logits[order[static_cast<size_t>(k)]];
  const float norm = ds.expert_weights_norm ? 1.0f / (sum + 1e-20f) : 1.0f;
  for (int k = 0; k < ds.n_expert_used; ++k) {
    const int e = order[static_cast<size_t>(k)];
    by_expert[static_cast<size_t>(e)].push_back({token, logits[e] * norm * ds.expert_weights_scale});
  }
}

// down(silu(gate x) * up x) for m rows of x -> y [m][n_embd].
void swiglu_mlp(const WeightMatrix& gate, const WeightMatrix& up, const WeightMatrix& down, const float* x, int64_t m,
                float* y, std::vector<float>& g, std::vector<float>& u, ThreadPool& pool) {
  const auto width = static_cast<size_t>(gate.rows);
  if (g.size() < width * static_cast<size_t>(m)) g.resize(width * static_cast<size_t>(m));
  if (u.size() < width * static_cast<size_t>(m)) u.resize(width * static_cast<size_t>(m));
  matmul(gate, x, m, g.data(), gate.rows, pool);
  matmul(up, x, m, u.data(), up.rows, pool);
  swiglu(g.data(), u.data(), m * gate.rows, g.data());
  matmul(down, g.data(), m, y, down.rows, pool);
}

}  // namespace

void moe_ffn(const LlamaModel& model, int layer, const float* xn, int64_t n, float* out, ThreadPool& pool) {
  const LlamaHparams& hp = model.hparams();
  const DeepseekHparams& ds = *hp.deepseek;
  const DeepseekBlock& b = model.deepseek_block(layer);
  const int64_t n_embd = hp.n_embd;

  std::vector<float> logits(static_cast<size_t>(n * ds.n_expert));
  matmul(b.gate_inp, xn, n, logits.data(), ds.n_expert, pool);
  std::vector<int> order(static_cast<size_t>(ds.n_expert));
  std::vector<std::vector<Route>> by_expert(static_cast<size_t>(ds.n_expert));
  for (int64_t t = 0; t < n; ++t) route_token(ds, b, logits.data() + t * ds.n_expert, order, by_expert, t);

  std::vector<float> g, u, x_rows, y_rows;
  // Shared experts first: they see every row, and their output starts the sum.
  if (ds.n_expert_shared > 0) {
    swiglu_mlp(b.gate_shexp, b.up_shexp, b.down_shexp, xn, n, out, g, u, pool);
  } else {
    std::fill(out, out + n * n_embd, 0.0f);
  }
  for (int e = 0; e < ds.n_expert; ++e) {
    const auto& routes = by_expert[static_cast<size_t>(e)];
    if (routes.empty()) continue;
    const auto m = static_cast<int64_t>(routes.size());
    x_rows.resize(static_cast<size_t>(m * n_embd));
    y_rows.resize(static_cast<size_t>(m * n_embd));
    for (int64_t i = 0; i < m; ++i)
      std::copy(xn + routes[static_cast<size_t>(i)].token * n_embd, xn + (routes[static_cast<size_t>(i)].token + 1) * n_embd,
                x_rows.begin() + i * n_embd);
    swiglu_mlp(b.gate_exps.at(e), b.up_exps.at(e), b.down_exps.at(e), x_rows.data(), m, y_rows.data(), g, u, pool);
    for (int64_t i = 0; i < m; ++i) {
      const Route& r = routes[static_cast<size_t>(i)];
      float* dst = out + r.token * n_embd;
      const float* src = y_rows.data() + i * n_embd;
      for (int64_t c = 0; c < n_embd; ++c) dst[c] += r.weight * src[c];
    }
  }
}

}  // namespace navee::deepseek
