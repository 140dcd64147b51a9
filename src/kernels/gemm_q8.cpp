// Picks the Q8 GEMM path (gemm_q8.hpp) for the active ISA and this CPU.

#include "gemm_q8.hpp"

#include <atomic>
#include <cstdlib>
#include <string>

namespace navee::kernels {

namespace {

GemmPath env_cap() {
  const char* env = std::getenv("NAVEE_GEMM");
  if (env == nullptr) return GemmPath::Avx512Vnni;
  const std::string s = env;
  if (s == "off") return GemmPath::None;
  if (s == "avx2") return GemmPath::Avx2;
  if (s == "avx512bw") return GemmPath::Avx512Bw;
  return GemmPath::Avx512Vnni;
}

std::atomic<GemmPath>& cap_table() {
  static std::atomic<GemmPath> cap{env_cap()};
  return cap;
}

}  // namespace

bool gemm_path_supported(GemmPath path) {
  const CpuFeatures& f = cpu_features();
  const bool avx2 = f.avx2 && f.fma && f.f16c;
  const bool bw = avx2 && f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq;
  switch (path) {
    case GemmPath::None: return true;
#if defined(__x86_64__)
    case GemmPath::Avx2: return avx2;
    case GemmPath::Avx512Bw: return bw;
    case GemmPath::Avx512Vnni: return bw && f.avx512vnni && f.avx512bf16;
#else
    default: (void)avx2; (void)bw; return false;
#endif
  }
  return false;
}

void cap_gemm_path(GemmPath cap) { cap_table().store(cap, std::memory_order_relaxed); }

GemmPath gemm_path(Isa isa) {
  const GemmPath cap = cap_table().load(std::memory_order_relaxed);
  GemmPath best = GemmPath::None;
  if (isa == Isa::Avx512) best = GemmPath::Avx512Vnni;
  else if (isa == Isa::Avx2) best = GemmPath::Avx512Bw;
  else return GemmPath::None;
  if (static_cast<int>(best) > static_cast<int>(cap)) best = cap;
  while (best != GemmPath::None && !gemm_path_supported(best)) best = static_cast<GemmPath>(static_cast<int>(best) - 1);
  return best;
}

const char* gemm_path_name(GemmPath path) {
  switch (path) {
    case GemmPath::None: return "off";
    case GemmPath::Avx2: return "avx2";
    case GemmPath::Avx512Bw: return "avx512bw";
    case GemmPath::Avx512Vnni: return "vnni";
  }
  return "unknown";
}

bool q8_gemm(DType type, GemmPath path, Q8Gemm& out) {
  out = Q8Gemm{};
  if (!gemm_path_supported(path)) return false;
  switch (path) {
#if defined(__x86_64__)
    case GemmPath::Avx2: return q8_gemm_avx2(type, out);
    case GemmPath::Avx512Bw: return q8_gemm_avx512bw(type, out);
    case GemmPath::Avx512Vnni: return q8_gemm_vnni(type, out);
#endif
    default: (void)type; return false;
  }
}

}  // namespace navee::kernels
