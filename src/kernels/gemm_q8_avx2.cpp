// AVX2 build of the Q8 GEMM (gemm_q8_x86.hpp): 8-row groups, maddubs on |w|.

#include "gemm_q8_x86.hpp"

namespace navee::kernels {

bool q8_gemm_avx2(DType type, Q8Gemm& out) {
  switch (type) {
    case DType::Q8_0: out = {8, DType::Q8_0, q8_bytes<8>, pack_rows<SrcQ8_0, 8>, run8_avx2}; return true;
    case DType::Q4_0: out = {8, DType::Q8_0, q8_bytes<8>, pack_rows<SrcQ4_0, 8>, run8_avx2}; return true;
    case DType::Q4_K: out = {8, DType::Q8_K, q4k_bytes<8>, pack_q4k<8>, run8_q4k_avx2}; return true;
    case DType::Q6_K: out = {8, DType::Q8_K, q6k_bytes<8>, pack_q6k<8>, run8_q6k_avx2}; return true;
    default: return false;
  }
}

}  // namespace navee::kernels
