#pragma once
// The checkout the tests were built from (config/, data/ and docs/ are read from there).

#include <filesystem>

namespace navee::test {

inline std::filesystem::path source_dir() { return NAVEE_SOURCE_DIR; }

}  // namespace navee::test
