#pragma once
// Wall-clock milliseconds for the time splits navee reports (preprocess, vision, prefill, per frame).

#include <chrono>

namespace navee {

// Milliseconds of std::chrono::steady_clock since t0.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace navee
