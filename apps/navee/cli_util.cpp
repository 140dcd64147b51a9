// Helpers shared by the navee subcommands (see cli_util.hpp).

#include "cli_util.hpp"

#include <navee/core/atomic_file.hpp>

#include <navee/core/error.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>
#include <unistd.h>

namespace navee::cli {
namespace {

constexpr uint64_t kMaxTokenFileBytes = uint64_t{256} << 20;  // far above any prompt; refuses junk early

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// Length of the valid UTF-8 sequence starting at s[i], or 0 when the bytes there are not one.
size_t valid_utf8_length(std::string_view s, size_t i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  size_t n = 0;
  if (b0 < 0x80) return 1;
  if (b0 >= 0xC2 && b0 <= 0xDF) n = 2;
  else if (b0 >= 0xE0 && b0 <= 0xEF) n = 3;
  else if (b0 >= 0xF0 && b0 <= 0xF4) n = 4;
  else return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return 0;
  }
  return n;
}

}  // namespace

std::vector<int32_t> parse_token_ids(std::string_view text, std::string_view source) {
  std::vector<int32_t> ids;
  size_t line = 1;
  size_t i = 0;
  while (i < text.size()) {
    if (is_space(text[i])) {
      if (text[i] == '\n') ++line;
      ++i;
      continue;
    }
    size_t end = i;
    while (end < text.size() && !is_space(text[end])) ++end;
    const std::string_view word = text.substr(i, end - i);
    int64_t value = -1;
    const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc{} || ptr != word.data() + word.size() || value < 0 || value > INT32_MAX) {
      fail("{}:{}: '{}' is not a token id (expected a non-negative integer below 2^31, ids separated by "
           "whitespace)",
           source, line, escape_for_terminal(truncate_for_display(word, 40)));
    }
    ids.push_back(static_cast<int32_t>(value));
    i = end;
  }
  return ids;
}

std::vector<int32_t> read_token_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail("{}: cannot read token file: {}", path.string(), ec.message());
  if (size > kMaxTokenFileBytes) {
    fail("{}: token file of {} is larger than the {} accepted", path.string(), human_bytes(size),
         human_bytes(kMaxTokenFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open token file: {}", path.string(), std::strerror(errno));
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) fail("{}: error while reading the token file", path.string());
  return parse_token_ids(text, path.string());
}

void check_token_ids(std::span<const int32_t> ids, int32_t n_vocab, std::string_view source) {
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0 || ids[i] >= n_vocab) {
      fail("{}: token {} (position {}) is outside the model's vocabulary of {}", source, ids[i], i, n_vocab);
    }
  }
}

void write_f32_file(const std::filesystem::path& path, std::span<const float> values) {
  write_file_atomically(path, std::as_bytes(values));
}

void write_text_file(const std::filesystem::path& path, std::string_view text) { write_text_file_atomically(path, text); }

std::string human_bytes(uint64_t n) {
  if (n < 1024) return fmt::format("{} B", n);
  static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(n) / 1024.0;
  size_t unit = 0;
  while (v >= 1024.0 && unit + 1 < std::size(kUnits)) {
    v /= 1024.0;
    ++unit;
  }
  return fmt::format("{:.2f} {}", v, kUnits[unit]);
}

std::string truncate_for_display(std::string_view s, size_t max_bytes) {
  if (s.size() <= max_bytes) return std::string(s);
  static constexpr std::string_view kMark = "...";
  size_t cut = max_bytes > kMark.size() ? max_bytes - kMark.size() : 0;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // not inside a character
  return fmt::format("{}{}", s.substr(0, cut), kMark);
}

std::string escape_for_terminal(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    const size_t n = valid_utf8_length(s, i);
    if (n > 1) {
      out.append(s.substr(i, n));
      i += n;
      continue;
    }
    switch (c) {
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\\': out += "\\\\"; break;
      default:
        if (n == 0 || static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
          out += fmt::format("\\x{:02X}", static_cast<unsigned char>(c));
        } else {
          out += c;
        }
    }
    ++i;
  }
  return out;
}

}  // namespace navee::cli
