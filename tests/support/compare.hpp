#pragma once
// Row-wise comparison of float matrices with the acceptance measures of golden/README.md:
// max absolute difference, cosine similarity and argmax agreement per row.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>

namespace navee::test {

struct Tolerance {
  double max_abs = 0.02;
  double min_cosine = 0.99999;
  double min_argmax_share = 1.0;  // fraction of rows whose argmax must agree
};

inline constexpr float kTieMargin = 1e-3f;

struct Comparison {
  double max_abs = 0;
  double min_cosine = 1;
  int64_t argmax_equal = 0;
  int64_t rows = 0;
};

inline Comparison compare_rows(std::span<const float> got, std::span<const float> want, int64_t rows) {
  Comparison c;
  c.rows = rows;
  const auto cols = static_cast<int64_t>(want.size()) / std::max<int64_t>(rows, 1);
  for (int64_t r = 0; r < rows; ++r) {
    const float* a = got.data() + r * cols;
    const float* b = want.data() + r * cols;
    double dot = 0, na = 0, nb = 0;
    for (int64_t i = 0; i < cols; ++i) {
      c.max_abs = std::max(c.max_abs, std::fabs(static_cast<double>(a[i]) - b[i]));
      dot += static_cast<double>(a[i]) * b[i];
      na += static_cast<double>(a[i]) * a[i];
      nb += static_cast<double>(b[i]) * b[i];
    }
    const double cosine = (na == 0 || nb == 0) ? (na == nb ? 1.0 : 0.0) : dot / std::sqrt(na * nb);
    c.min_cosine = std::min(c.min_cosine, cosine);
    // A row whose reference top two differ by less than kTieMargin is a tie: picking either is correct
    // (golden/exit has rows with gaps of 3e-4, far below any tolerance on the values themselves).
    const auto ours = std::max_element(a, a + cols) - a;
    const float best = *std::max_element(b, b + cols);
    if (b[ours] >= best - kTieMargin) ++c.argmax_equal;
  }
  return c;
}

inline std::string describe(const Comparison& c) {
  return "max_abs=" + std::to_string(c.max_abs) + " min_cosine=" + std::to_string(c.min_cosine) +
         " argmax_equal=" + std::to_string(c.argmax_equal) + "/" + std::to_string(c.rows);
}

// Asserts (non-fatally) that got matches want within tol; returns the measures for reporting.
inline Comparison expect_close(std::span<const float> got, std::span<const float> want, int64_t rows,
                               const Tolerance& tol, const std::string& what) {
  EXPECT_EQ(got.size(), want.size()) << what;
  if (got.size() != want.size()) return {};
  const Comparison c = compare_rows(got, want, rows);
  EXPECT_LE(c.max_abs, tol.max_abs) << what << ": " << describe(c);
  EXPECT_GE(c.min_cosine, tol.min_cosine) << what << ": " << describe(c);
  EXPECT_GE(static_cast<double>(c.argmax_equal), tol.min_argmax_share * static_cast<double>(rows) - 1e-9)
      << what << ": " << describe(c);
  return c;
}

// golden/README.md's measure for hidden states, image rows and vision features: max abs within `share`
// of the reference's scale (its largest |value|) and cosine >= 0.99999 per row. Returns the measures.
inline Comparison expect_close_to_scale(std::span<const float> got, std::span<const float> want, int64_t rows,
                                        const std::string& what, double share = 0.02) {
  EXPECT_EQ(got.size(), want.size()) << what;
  if (got.size() != want.size()) return {};
  float scale = 0;
  for (float v : want) scale = std::max(scale, std::fabs(v));
  const Comparison c = compare_rows(got, want, rows);
  EXPECT_LE(c.max_abs, share * scale) << what << ": " << describe(c) << " scale " << scale;
  EXPECT_GE(c.min_cosine, 0.99999) << what << ": " << describe(c);
  return c;
}

// golden/README.md acceptance per weight type of the fixture name ("tiny-llama-q4_k_m" -> quantized).
inline Tolerance golden_tolerance(const std::string& fixture) {
  if (fixture.ends_with("bf16")) return {0.1, 0.9999, 1.0};
  if (fixture.ends_with("f32") || fixture.ends_with("f16")) return {0.02, 0.99999, 1.0};
  return {0.3, 0.999, 0.8};
}

}  // namespace navee::test
