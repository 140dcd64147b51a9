#pragma once
// Output files written whole or not at all: the bytes go to a temporary file beside the target (same
// file system, so the rename is atomic; the pid keeps concurrent writers apart), are flushed to disk, and
// the temporary is renamed over the target. Readers never see a partial file, and a failure leaves any
// earlier file intact. Errors are navee::Error naming the path.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

namespace navee {

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes);
void write_text_file_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace navee
