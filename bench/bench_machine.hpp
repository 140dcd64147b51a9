#pragma once
// What every benchmark prints about where it ran: results are recorded per machine class with the CPU
// named, and stamped with the time they were taken.

#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>

namespace navee::bench {

// /proc/cpuinfo's first "model name", or "unknown".
inline std::string cpu_model_name() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  return "unknown";
}

// ISO 8601, UTC: 2026-12-17T13:28:42Z.
inline std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The build directory: the parent of bin/, where the benchmark executables live (the working directory
// when /proc/self/exe cannot be read).
inline std::filesystem::path build_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path().parent_path();
}

}  // namespace navee::bench
