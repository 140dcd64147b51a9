#pragma once
// XCDR1 ("classic" CDR, the encoding ROS 2 uses for its final, keyless types over DDS and in rosbag2) at
// the level of primitives, strings and sequence lengths. codec.hpp builds whole messages on top.
//
// Wire rules (OMG CDR as rmw_cyclonedds writes it, docs/ros-messages.md):
//   * a 4-byte encapsulation header: 00 01 = CDR_LE, 00 00 = CDR_BE, then two option bytes;
//   * every primitive is aligned to its own size (at most 8) counted from the byte after the header;
//   * bool and uint8 are one byte; string = uint32 length including the NUL, the bytes, the NUL;
//   * a sequence is a uint32 element count, then the elements; fixed arrays have no prefix;
//   * the writer pads the whole message with zeros to a multiple of 4 bytes.
//
// The reader checks every read against the bytes left and reports a failure through navee::Error naming the
// source (what the caller says the bytes are, e.g. "bag.db3 message 17"), the field path the decoder is at
// (e.g. "pose.covariance[3]"), the byte offset (counted from the first header byte) and what was expected.

#include <navee/core/error.hpp>
#include <navee/ros/type_traits.hpp>

#include <array>
#include <bit>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace navee::ros {

// A CDR primitive other than bool (which is one byte 0 or 1 and has its own calls): integers, float, double.
template <class T>
concept CdrPrimitive = std::is_arithmetic_v<T> && !std::same_as<T, bool> &&
                       (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);

// Encapsulation identifiers of the RTPS serialized payload header (DDS-XTypes 1.3, 7.6.3.1.2).
namespace encapsulation {
inline constexpr uint16_t kCdrBe = 0x0000;
inline constexpr uint16_t kCdrLe = 0x0001;
inline constexpr uint16_t kPlCdrBe = 0x0002;
inline constexpr uint16_t kPlCdrLe = 0x0003;
inline constexpr uint16_t kCdr2Be = 0x0006;
inline constexpr uint16_t kCdr2Le = 0x0007;
inline constexpr uint16_t kDCdr2Be = 0x0008;
inline constexpr uint16_t kDCdr2Le = 0x0009;
inline constexpr uint16_t kPlCdr2Be = 0x000a;
inline constexpr uint16_t kPlCdr2Le = 0x000b;
// "CDR_LE", "PL_CDR2_BE", ... or "" for an identifier DDS does not define.
std::string_view name(uint16_t id);
}  // namespace encapsulation

namespace detail {
template <class T>
T byteswap(T value) {
  auto raw = std::bit_cast<std::array<unsigned char, sizeof(T)>>(value);
  for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  return std::bit_cast<T>(raw);
}
}  // namespace detail

// Writes one message, little-endian (CDR_LE), as rmw_cyclonedds does on every machine ROS 2 runs on.
class CdrWriter {
 public:
  CdrWriter();

  template <CdrPrimitive T>
  void write(T value) {
    align(sizeof(T));
    if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) value = detail::byteswap(value);
    const size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &value, sizeof(T));
  }
  void write_bool(bool value) { bytes_.push_back(value ? 1 : 0); }
  void write_string(std::string_view text);
  // A sequence's element count; what names the field for the error when it does not fit uint32.
  void write_length(size_t count, std::string_view what);
  // The elements of a fixed array or sequence of one primitive type: aligned once, then packed.
  template <CdrPrimitive T>
  void write_array(std::span<const T> values) {
    if (values.empty()) return;  // rmw aligns nothing for an empty run either: the next field aligns itself
    align(sizeof(T));
    const size_t at = bytes_.size();
    bytes_.resize(at + values.size_bytes());
    if constexpr (std::endian::native == std::endian::little || sizeof(T) == 1) {
      std::memcpy(bytes_.data() + at, values.data(), values.size_bytes());
    } else {
      for (size_t i = 0; i < values.size(); ++i) {
        const T v = detail::byteswap(values[i]);
        std::memcpy(bytes_.data() + at + i * sizeof(T), &v, sizeof(T));
      }
    }
  }

  // Bytes written so far, the header included.
  size_t size() const { return bytes_.size(); }
  // The message, padded with zeros to a multiple of 4 bytes. The writer is left empty.
  std::vector<uint8_t> finish();

 private:
  void align(size_t alignment);
  std::vector<uint8_t> bytes_;
};

// Reads one message of either byte order. Holds a view of the bytes: they must outlive the reader.
class CdrReader {
 public:
  // Reads and checks the encapsulation header: CDR_LE and CDR_BE are accepted (the two option bytes are
  // ignored); PL_CDR, the XCDR2 kinds and anything else are refused by name.
  CdrReader(std::span<const uint8_t> message, std::string_view source);

  uint16_t encapsulation_id() const { return id_; }
  bool big_endian() const { return id_ == encapsulation::kCdrBe; }
  // Position in the message, counted from the first header byte (the offset errors report).
  size_t offset() const { return pos_; }
  size_t remaining() const { return bytes_.size() - pos_; }

  // The field path errors name: push a field name or a sequence/array index while decoding inside it.
  void push_field(std::string_view name) { path_.push_back({name, 0}); }
  void push_index(size_t index) { path_.push_back({{}, index}); }
  void pop() { path_.pop_back(); }
  std::string path() const;

  template <CdrPrimitive T>
  T read() {
    ensure(sizeof(T), sizeof(T), type_name<T>());
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (swap_ && sizeof(T) > 1) value = detail::byteswap(value);
    return value;
  }
  // One byte, 0 or 1; anything else is refused (a misread layout, most often).
  bool read_bool();
  // A zero length prefix is read as the empty string (some DDS writers send it); otherwise the length must
  // fit the bytes left and the last byte must be the NUL.
  std::string read_string();
  // A sequence's element count, refused (before anything is allocated) when count * min_element_bytes
  // exceeds the bytes left.
  uint32_t read_length(size_t min_element_bytes);
  // The elements of a fixed array or sequence of one primitive type. On a short message the error names the
  // first element that is missing, as "[i]" after the current path.
  template <CdrPrimitive T>
  void read_array(std::span<T> out) {
    if (out.empty()) return;
    const size_t pad = padding(sizeof(T));
    if (pad > remaining() || out.size_bytes() > remaining() - pad) {
      // Report the first missing element at its own offset.
      const size_t whole = pad > remaining() ? 0 : (remaining() - pad) / sizeof(T);
      push_index(whole);
      if (pad <= remaining()) pos_ += pad + whole * sizeof(T);
      fail_expected(sizeof(T), pad <= remaining() ? 0 : pad, type_name<T>());
    }
    pos_ += pad;
    std::memcpy(out.data(), bytes_.data() + pos_, out.size_bytes());
    pos_ += out.size_bytes();
    if (swap_ && sizeof(T) > 1)
      for (T& v : out) v = detail::byteswap(v);
  }

  // Throws navee::Error: "<source>: <path> at byte <offset>: <what>".
  [[noreturn]] void fail(std::string_view what) const;

 private:
  struct PathPart {
    std::string_view name;  // empty for an index
    size_t index;
  };
  template <class T>
  static constexpr std::string_view type_name() {
    return primitive_ros_name<T>();
  }
  // Alignment padding before a value of this alignment at the current position (relative to the body).
  size_t padding(size_t alignment) const { return (alignment - (pos_ - 4) % alignment) % alignment; }
  // Skips the padding before a value, or fails naming the value when padding + size bytes are not there.
  void ensure(size_t alignment, size_t size, std::string_view what) {
    const size_t pad = padding(alignment);
    if (pad > remaining() || size > remaining() - pad) fail_expected(size, pad, what);
    pos_ += pad;
  }
  [[noreturn]] void fail_expected(size_t size, size_t pad, std::string_view what) const;

  std::span<const uint8_t> bytes_;
  std::string source_;
  size_t pos_ = 0;
  uint16_t id_ = encapsulation::kCdrLe;
  bool swap_ = false;
  std::vector<PathPart> path_;
};

}  // namespace navee::ros
