#pragma once
// Which SIMD path the kernels take. Detected once at start-up (the one global the style allows);
// NAVEE_ISA=scalar|avx2|avx512|neon in the environment, or force_isa(), caps it (tests and benchmarks
// compare paths this way). Asking for more than the CPU has falls back to the best it does have.

#include <string_view>

namespace navee {

enum class Isa { Scalar = 0, Avx2 = 1, Avx512 = 2, Neon = 3 };

struct CpuFeatures {
  bool avx2 = false, fma = false, f16c = false;
  bool avx512f = false, avx512bw = false, avx512vl = false, avx512dq = false;
  bool avx512vnni = false, avx512bf16 = false;
  bool neon = false, dotprod = false;
};

const CpuFeatures& cpu_features();
Isa best_isa();                      // best path this CPU and this build support
Isa active_isa();                    // what kernels use now
void force_isa(Isa isa);             // clamps to what is supported; returns via active_isa()
bool isa_supported(Isa isa);
std::string_view isa_name(Isa isa);  // "scalar", "avx2", "avx512", "neon"

}  // namespace navee
