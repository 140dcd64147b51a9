// Lat(l) for any exit layer from the few layers bench-exits measured.

#include <navee/core/error.hpp>
#include <navee/ee/selection.hpp>

#include <algorithm>
#include <cmath>

namespace navee {

namespace {

double total_ms(const LayerLatency& m, int n_answer_tokens) {
  return m.vision_ms + m.prefill_ms + n_answer_tokens * m.decode_ms;
}

// The line through two measurements, at layer x (a != b in exit layer).
LayerLatency along_line(const LayerLatency& a, const LayerLatency& b, double x) {
  const double t = (x - a.exit_layer) / static_cast<double>(b.exit_layer - a.exit_layer);
  const auto lerp = [t](double va, double vb) { return std::max(0.0, va + t * (vb - va)); };
  LayerLatency r;
  r.vision_ms = lerp(a.vision_ms, b.vision_ms);
  r.prefill_ms = lerp(a.prefill_ms, b.prefill_ms);
  r.decode_ms = lerp(a.decode_ms, b.decode_ms);
  return r;
}

}  // namespace

double expected_latency_ms(const Profile& p, double exit_layer, int n_answer_tokens) {
  if (n_answer_tokens < 0) fail("expected latency: n_answer_tokens = {}, expected >= 0", n_answer_tokens);
  if (!std::isfinite(exit_layer)) fail("expected latency: exit layer {} is not finite", exit_layer);
  if (p.latency.empty()) return 0.0;

  // Profiles built in memory may be unsorted or repeat a layer: keep one measurement per layer.
  std::vector<LayerLatency> points = p.latency;
  std::stable_sort(points.begin(), points.end(),
                   [](const LayerLatency& a, const LayerLatency& b) { return a.exit_layer < b.exit_layer; });
  points.erase(std::unique(points.begin(), points.end(),
                           [](const LayerLatency& a, const LayerLatency& b) { return a.exit_layer == b.exit_layer; }),
               points.end());

  if (points.size() == 1) {
    // One measurement gives no slope: decoder work scales with the blocks run, vision does not.
    const LayerLatency& m = points.front();
    if (m.exit_layer < 1) return total_ms(m, n_answer_tokens);
    const double share = exit_layer / m.exit_layer;
    return m.vision_ms + share * (m.prefill_ms + n_answer_tokens * m.decode_ms);
  }
  // The segment containing exit_layer, or the end segment nearest to it.
  size_t hi = 1;
  while (hi + 1 < points.size() && points[hi].exit_layer < exit_layer) ++hi;
  return total_ms(along_line(points[hi - 1], points[hi], exit_layer), n_answer_tokens);
}

}  // namespace navee
