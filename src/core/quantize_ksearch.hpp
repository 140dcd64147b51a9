#pragma once
// The scale searches of ggml's K-quant reference quantizers (make_qx_quants, make_q3_quants,
// make_qkx2_quants). They are what makes those formats deterministic but not simple: each tries a few
// candidate scales around the naive one and keeps the one with least weighted error.

#include <cstdint>

namespace navee::quant {

// ggml's threshold below which a group of values counts as all zero (its GROUP_MAX_EPS).
inline constexpr float kGroupMaxEps = 1e-15f;

// Symmetric levels -nmax..nmax-1 stored as L = level + nmax. rmse_type 1 weighs by x^2 (when qw is null).
// Returns the scale.
float make_qx_quants(int n, int nmax, const float* x, int8_t* L, int rmse_type, const float* qw);

// Symmetric 3-bit search with per-element refinement (Q3_K). L = level + nmax.
float make_q3_quants(int n, int nmax, const float* x, int8_t* L, bool do_rmse);

// Asymmetric levels 0..nmax with a min (Q2_K, Q4_K, Q5_K). Returns the scale; *the_min = -min >= 0.
float make_qkx2_quants(int n, int nmax, const float* x, const float* weights, uint8_t* L, float* the_min,
                       uint8_t* Laux, float rmin, float rdelta, int nstep, bool use_mad);

}  // namespace navee::quant
