#pragma once
// Small helpers shared by the navee subcommands: token-id files, raw f32 output files, and text for
// terminals. Errors are navee::Error naming the file (and line and word) at fault.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::cli {

// Whitespace-separated decimal token ids (the golden `tokens.txt` format). `source` names the text in
// messages ("prompt.txt", "--tokens"); a bad word is reported with its line number and the word itself.
std::vector<int32_t> parse_token_ids(std::string_view text, std::string_view source);
std::vector<int32_t> read_token_file(const std::filesystem::path& path);

// Throws when an id is not below n_vocab, naming `source`, the position and the id.
void check_token_ids(std::span<const int32_t> ids, int32_t n_vocab, std::string_view source);

// Raw little-endian float32, no header (the golden `.f32` format). Written to a temporary file beside
// `path` and renamed over it, so a failure never leaves a partial file behind.
void write_f32_file(const std::filesystem::path& path, std::span<const float> values);
// The same for text (JSON, SVG); both through navee/core/atomic_file.hpp.
void write_text_file(const std::filesystem::path& path, std::string_view text);

// "512 B", "1.50 KiB", "3.20 MiB", "7.00 GiB".
std::string human_bytes(uint64_t n);

// At most max_bytes bytes of `s`, cut at a UTF-8 character boundary and marked with "..." when cut.
std::string truncate_for_display(std::string_view s, size_t max_bytes);

// Control characters and invalid UTF-8 as C escapes (\n, \t, \x01), so that a piece prints on one line.
std::string escape_for_terminal(std::string_view s);

}  // namespace navee::cli
