#pragma once
// The SIMD paths a kernel test compares against the scalar reference, and an RAII guard that restores the
// ISA the process had when the test ends (even on a failed assertion).

#include <navee/kernels/cpu_features.hpp>

#include <vector>

namespace navee::test {

// Every non-scalar ISA this CPU and build can run (empty on a CPU without any: the comparisons then have
// nothing to compare, which the tests report).
inline std::vector<Isa> simd_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::Avx2, Isa::Avx512, Isa::Neon})
    if (isa_supported(isa)) out.push_back(isa);
  return out;
}

class IsaGuard {
 public:
  // Keeps the active ISA (the test forces others itself) ...
  IsaGuard() : saved_(active_isa()) {}
  // ... or forces `isa` until the guard ends.
  explicit IsaGuard(Isa isa) : saved_(active_isa()) { force_isa(isa); }
  ~IsaGuard() { force_isa(saved_); }
  IsaGuard(const IsaGuard&) = delete;
  IsaGuard& operator=(const IsaGuard&) = delete;

 private:
  Isa saved_;
};

}  // namespace navee::test
