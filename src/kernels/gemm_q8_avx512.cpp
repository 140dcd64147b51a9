// AVX-512 VNNI build of the Q8 GEMM (gemm_q8_x86.hpp): 16-row groups, vpdpbusd on unsigned activations.

// GCC 12 reports its own _mm512_undefined_* placeholders as maybe-uninitialized under -O3.
#if defined(__GNUC__) && !defined(__clang__)  // GCC 12 only: false positives in its AVX-512 headers
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "gemm_q8_x86.hpp"

namespace navee::kernels {

bool q8_gemm_vnni(DType type, Q8Gemm& out) {
  switch (type) {
    case DType::Q8_0: out = {16, DType::Q8_0, q8_bytes<16>, pack_rows<SrcQ8_0, 16>, run16_vnni}; return true;
    case DType::Q4_0: out = {16, DType::Q8_0, q8_bytes<16>, pack_rows<SrcQ4_0, 16>, run16_vnni}; return true;
    case DType::Q4_K: out = {16, DType::Q8_K, q4k_bytes<16>, pack_q4k<16>, run16_q4k<true>}; return true;
    case DType::Q6_K: out = {16, DType::Q8_K, q6k_bytes<16>, pack_q6k<16>, run16_q6k<true>}; return true;
    default: return false;
  }
}

}  // namespace navee::kernels
