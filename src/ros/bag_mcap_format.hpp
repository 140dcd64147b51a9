#pragma once
// MCAP record layouts shared by the reader and the writer (foxglove/mcap docs/specification/README.md):
// opcodes, little-endian field access with bounds checks, and where-in-the-file error prefixes.

#include <navee/core/error.hpp>

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::ros::detail::mcap {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr uint64_t kRecordPrefix = 9;  // opcode u8 + content length u64

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
inline constexpr uint64_t kFooterContent = 8 + 8 + 4;
inline constexpr uint64_t kMessageHeader = 2 + 4 + 8 + 8;  // channel_id, sequence, log_time, publish_time

inline std::string op_name(uint8_t op) {
  static constexpr const char* kNames[] = {"?",         "Header",     "Footer",          "Schema",     "Channel",
                                           "Message",   "Chunk",      "MessageIndex",    "ChunkIndex", "Attachment",
                                           "AttachmentIndex", "Statistics", "Metadata", "MetadataIndex",
                                           "SummaryOffset",   "DataEnd"};
  if (op >= 1 && op <= 0x0F) return kNames[op];
  return fmt::format("opcode 0x{:02X}", op);
}

inline uint16_t le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | p[1] << 8); }
inline uint32_t le32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}
inline uint64_t le64(const uint8_t* p) { return uint64_t{le32(p)} | uint64_t{le32(p + 4)} << 32; }

// Where a record is: "<file>: Channel record at offset 123" or, inside a chunk, "<file>: Chunk at offset
// 4567: Message record at offset 89 of its records". Formatted only when an error is raised.
struct Where {
  const std::string* file = nullptr;
  uint64_t offset = 0;
  uint8_t op = 0;
  uint64_t chunk = kNoChunk;
  static constexpr uint64_t kNoChunk = ~uint64_t{0};
  std::string str() const {
    if (chunk == kNoChunk) return fmt::format("{}: {} record at offset {}", *file, op_name(op), offset);
    return fmt::format("{}: Chunk at offset {}: {} record at offset {} of its records", *file, chunk, op_name(op), offset);
  }
};

// Reads the fields of one record's content in order; running past the end names the record and field.
class Fields {
 public:
  Fields(std::span<const uint8_t> bytes, const Where& where) : bytes_(bytes), where_(&where) {}
  uint8_t u8(const char* field) { return *take(1, field); }
  uint16_t u16(const char* field) { return le16(take(2, field)); }
  uint32_t u32(const char* field) { return le32(take(4, field)); }
  uint64_t u64(const char* field) { return le64(take(8, field)); }
  std::string_view str(const char* field) {
    const uint32_t n = u32(field);
    const uint8_t* p = take(n, field);
    return {reinterpret_cast<const char*>(p), n};
  }
  std::span<const uint8_t> bytes32(const char* field) {
    const uint32_t n = u32(field);
    return {take(n, field), n};
  }
  std::span<const uint8_t> bytes64(const char* field) {
    const uint64_t n = u64(field);
    if (n > left()) too_short(n, field);
    return {take(static_cast<size_t>(n), field), static_cast<size_t>(n)};
  }
  // A Map or Array: uint32 byte length, then its entries, read from the returned Fields.
  Fields sub(const char* field) { return Fields(bytes32(field), *where_); }
  std::span<const uint8_t> rest() {
    auto r = bytes_.subspan(pos_);
    pos_ = bytes_.size();
    return r;
  }
  size_t left() const { return bytes_.size() - pos_; }
  bool done() const { return pos_ == bytes_.size(); }
  const Where& where() const { return *where_; }

 private:
  const uint8_t* take(uint64_t n, const char* field) {
    if (n > left()) too_short(n, field);
    const uint8_t* p = bytes_.data() + pos_;
    pos_ += static_cast<size_t>(n);
    return p;
  }
  [[noreturn]] void too_short(uint64_t n, const char* field) const {
    fail("{}: field '{}' needs {} bytes but only {} are left in the record", where_->str(), field, n, left());
  }
  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  const Where* where_;
};

// Little-endian serialization for the writer.
class Out {
 public:
  std::vector<uint8_t> bytes;
  void u8(uint8_t v) { bytes.push_back(v); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void raw(std::span<const uint8_t> b) { bytes.insert(bytes.end(), b.begin(), b.end()); }
  void raw(std::string_view s) { bytes.insert(bytes.end(), s.begin(), s.end()); }
  void str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    raw(s);
  }
  // Starts a record; finish_record() fills its length.
  size_t begin_record(uint8_t op) {
    u8(op);
    const size_t at = bytes.size();
    u64(0);
    return at;
  }
  void finish_record(size_t at) { patch64(at, bytes.size() - at - 8); }
  size_t begin_len32() {
    const size_t at = bytes.size();
    u32(0);
    return at;
  }
  void finish_len32(size_t at) {
    const auto n = static_cast<uint32_t>(bytes.size() - at - 4);
    for (int i = 0; i < 4; ++i) bytes[at + static_cast<size_t>(i)] = static_cast<uint8_t>(n >> (8 * i));
  }
  void patch64(size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes[at + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
  }

 private:
  void put(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
};

}  // namespace navee::ros::detail::mcap
