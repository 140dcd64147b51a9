#pragma once
// Locating ../shared (fixtures and golden outputs). A user's clone has no ../shared: tests that need it
// skip with a message naming the missing path. NAVEE_SHARED_DIR in the environment overrides the default.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace navee::test {

inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("NAVEE_SHARED_DIR"); env != nullptr && *env != '\0') return env;
  return NAVEE_SHARED_DIR_DEFAULT;
}

inline std::filesystem::path shared_path(const std::string& relative) { return shared_dir() / relative; }

// Raw little-endian float32 file.
inline std::vector<float> read_f32_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) ADD_FAILURE() << "cannot open " << p;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<size_t>(in.tellg());
  in.seekg(0);
  std::vector<float> v(size / sizeof(float));
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  return v;
}

// A whole file as bytes ("" when it cannot be opened: the comparison that follows then fails).
inline std::string read_text_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string s;
  if (in) s.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return s;
}

// Whitespace-separated integers.
inline std::vector<int32_t> read_ids_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) ADD_FAILURE() << "cannot open " << p;
  std::vector<int32_t> ids;
  int64_t v = 0;
  while (in >> v) ids.push_back(static_cast<int32_t>(v));
  return ids;
}

}  // namespace navee::test

// Skips the current test when a path under ../shared is missing.
#define NAVEE_REQUIRE_SHARED(relative)                                                           \
  do {                                                                                           \
    const auto navee_p_ = ::navee::test::shared_path(relative);                                  \
    if (!std::filesystem::exists(navee_p_))                                                      \
      GTEST_SKIP() << "shared data not found: " << navee_p_.string()                            \
                   << " (clone ../shared beside the project or set NAVEE_SHARED_DIR)";           \
  } while (0)
