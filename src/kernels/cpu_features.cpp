#include <navee/kernels/cpu_features.hpp>

#include <algorithm>
#include <cstdint>
#include <atomic>
#include <cstdlib>
#include <string>

#if defined(__x86_64__)
#include <cpuid.h>
#endif

#if defined(__aarch64__)
#include <sys/auxv.h>
#ifndef HWCAP_ASIMDDP
#define HWCAP_ASIMDDP (1 << 20)
#endif
#endif

namespace navee {

namespace {

CpuFeatures detect() {
  CpuFeatures f;
#if defined(__x86_64__)
  // CPUID directly (GCC's and clang's __builtin_cpu_supports know different feature names), and XGETBV
  // to check that the OS saves the AVX and AVX-512 register state.
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (__get_cpuid(1, &a, &b, &c, &d) == 0) return f;
  const bool osxsave = (c >> 27) & 1;
  const bool fma = (c >> 12) & 1, avx = (c >> 28) & 1, f16c = (c >> 29) & 1;
  uint64_t xcr0 = 0;
  if (osxsave) {
    uint32_t lo = 0, hi = 0;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    xcr0 = (uint64_t{hi} << 32) | lo;
  }
  const bool os_avx = (xcr0 & 0x6) == 0x6;
  const bool os_avx512 = os_avx && (xcr0 & 0xE0) == 0xE0;
  unsigned b7 = 0, c7 = 0, a71 = 0;
  if (__get_cpuid_count(7, 0, &a, &b7, &c7, &d) != 0 && a >= 1) {
    unsigned b71 = 0, c71 = 0, d71 = 0;
    __get_cpuid_count(7, 1, &a71, &b71, &c71, &d71);
  }
  f.fma = os_avx && fma;
  f.f16c = os_avx && avx && f16c;
  f.avx2 = os_avx && avx && ((b7 >> 5) & 1);
  f.avx512f = os_avx512 && ((b7 >> 16) & 1);
  f.avx512dq = os_avx512 && ((b7 >> 17) & 1);
  f.avx512bw = os_avx512 && ((b7 >> 30) & 1);
  f.avx512vl = os_avx512 && ((b7 >> 31) & 1);
  f.avx512vnni = os_avx512 && ((c7 >> 11) & 1);
  f.avx512bf16 = os_avx512 && ((a71 >> 5) & 1);
#elif defined(__aarch64__)
  f.neon = true;  // mandatory on ARMv8-A
  f.dotprod = (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#endif
  return f;
}

Isa detect_best(const CpuFeatures& f) {
#if defined(__x86_64__)
  if (f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq && f.avx512vnni && f.avx512bf16 && f.fma && f.f16c)
    return Isa::Avx512;
  if (f.avx2 && f.fma && f.f16c) return Isa::Avx2;
#elif defined(__aarch64__)
  // The NEON kernels use the dot-product instructions (ARMv8.2); older cores take the scalar path.
  if (f.neon && f.dotprod) return Isa::Neon;
#endif
  (void)f;
  return Isa::Scalar;
}

Isa parse_env_cap(Isa best) {
  const char* env = std::getenv("NAVEE_ISA");
  if (env == nullptr) return best;
  const std::string s = env;
  Isa want = best;
  if (s == "scalar") want = Isa::Scalar;
  else if (s == "avx2") want = Isa::Avx2;
  else if (s == "avx512") want = Isa::Avx512;
  else if (s == "neon") want = Isa::Neon;
  return isa_supported(want) ? want : best;
}

// The CPU-feature table: the one global the style allows. Function-local statics so that code running in
// other files' static initialisers (benchmark registration) sees the detected values, not zeros.
const CpuFeatures& features_table() {
  static const CpuFeatures f = detect();
  return f;
}
Isa best_table() {
  static const Isa b = detect_best(features_table());
  return b;
}
std::atomic<Isa>& active_table() {
  static std::atomic<Isa> a{parse_env_cap(best_table())};
  return a;
}

}  // namespace

const CpuFeatures& cpu_features() { return features_table(); }
Isa best_isa() { return best_table(); }
Isa active_isa() { return active_table().load(std::memory_order_relaxed); }

bool isa_supported(Isa isa) {
  switch (isa) {
    case Isa::Scalar: return true;
    case Isa::Avx2:
    case Isa::Avx512:
      // AVX-512 machines run the AVX2 path too; an AVX2 machine cannot run AVX-512.
      return best_isa() == Isa::Avx512 || (isa == Isa::Avx2 && best_isa() == Isa::Avx2);
    case Isa::Neon: return best_isa() == Isa::Neon;
  }
  return false;
}

void force_isa(Isa isa) { active_table().store(isa_supported(isa) ? isa : best_isa(), std::memory_order_relaxed); }

std::string_view isa_name(Isa isa) {
  switch (isa) {
    case Isa::Scalar: return "scalar";
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
    case Isa::Neon: return "neon";
  }
  return "unknown";
}

}  // namespace navee
