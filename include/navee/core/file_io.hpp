#pragma once
// Whole-file reads with errors that name the file (for the small files: configs, frames, fixtures; models
// are memory-mapped instead, mapped_file.hpp).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace navee {

// Throws navee::Error naming the path when it cannot be opened or read, or is bigger than max_bytes.
std::vector<uint8_t> read_binary_file(const std::filesystem::path& path, uint64_t max_bytes = 1ull << 30);
std::string read_text_file(const std::filesystem::path& path, uint64_t max_bytes = 1ull << 30);

}  // namespace navee
