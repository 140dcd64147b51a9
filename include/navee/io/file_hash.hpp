#pragma once
// SHA-256 of files: what identifies the model files a profile or an exit table was made with (a path can
// point to another file tomorrow; the hash cannot).

#include <filesystem>
#include <string>
#include <string_view>

namespace navee {

class Progress;

// Lower-case hex digest of the whole file, read in large blocks; errors name the path.
std::string sha256_file(const std::filesystem::path& path, Progress* progress = nullptr);
std::string sha256_hex(std::string_view bytes);

}  // namespace navee
