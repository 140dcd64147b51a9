#pragma once
// A read position over an untrusted byte image. Every read is bounds-checked first, so no read can go past
// the end; a short read throws navee::Error naming the file, the field being read and the byte offset.
// Fields are described by a callable so that the (allocating) description is built only on failure.

#include <navee/core/error.hpp>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

namespace navee::gguf::detail {

static_assert(std::endian::native == std::endian::little, "GGUF is little-endian; big-endian hosts are not supported");

// "<file>: <field>: <problem> (at byte <offset>)": the shape of every reader error.
[[noreturn]] inline void fail_at(std::string_view file, const std::string& field, std::string_view problem,
                                 uint64_t offset) {
  fail("{}: {}: {} (at byte {})", file, field, problem, offset);
}

// A name read from the file, fit for a message: control bytes escaped, long names cut (a hostile key may be
// a gigabyte of terminal escapes).
inline std::string shown(std::string_view name) {
  constexpr size_t kMaxShown = 80;
  std::string out;
  for (size_t i = 0; i < name.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7F) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  if (name.size() > kMaxShown) out += fmt::format("... ({} bytes)", name.size());
  return out;
}

class Cursor {
 public:
  Cursor(std::span<const std::byte> bytes, std::string_view file) : bytes_(bytes), file_(file) {}

  size_t offset() const { return pos_; }
  size_t remaining() const { return bytes_.size() - pos_; }
  std::string_view file() const { return file_; }

  template <typename T, typename Describe>
  T scalar(Describe&& what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, take(sizeof(T), what).data(), sizeof(T));
    return v;
  }

  // A GGUF string: u64 length, then that many bytes (no terminator). The length is checked against the
  // limit and the bytes left before anything is allocated.
  template <typename Describe>
  std::string string(uint64_t max_bytes, Describe&& what) {
    const size_t at = pos_;
    const auto n = scalar<uint64_t>(what);
    if (n > max_bytes)
      fail_at(file_, what(), fmt::format("string length {} exceeds the limit of {} bytes", n, max_bytes), at);
    if (n > remaining())
      fail_at(file_, what(),
              fmt::format("string length {} runs past the end of the file ({} bytes left)", n, remaining()), at);
    const auto s = take(static_cast<size_t>(n), what);
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }

 private:
  template <typename Describe>
  std::span<const std::byte> take(size_t n, Describe&& what) {
    if (n > remaining())
      fail_at(file_, what(),
              fmt::format("expected {} bytes, found {} before the end of the file (truncated?)", n, remaining()),
              pos_);
    const auto s = bytes_.subspan(pos_, n);
    pos_ += n;
    return s;
  }

  std::span<const std::byte> bytes_;
  std::string_view file_;
  size_t pos_ = 0;
};

}  // namespace navee::gguf::detail
