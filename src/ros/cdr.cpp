// XCDR1 writer and bounds-checked reader (include/navee/ros/cdr.hpp).

#include <navee/ros/cdr.hpp>

#include <limits>

namespace navee::ros {

std::string_view encapsulation::name(uint16_t id) {
  switch (id) {
    case kCdrBe: return "CDR_BE";
    case kCdrLe: return "CDR_LE";
    case kPlCdrBe: return "PL_CDR_BE";
    case kPlCdrLe: return "PL_CDR_LE";
    case 0x0004: return "XML";
    case kCdr2Be: return "CDR2_BE";
    case kCdr2Le: return "CDR2_LE";
    case kDCdr2Be: return "D_CDR2_BE";
    case kDCdr2Le: return "D_CDR2_LE";
    case kPlCdr2Be: return "PL_CDR2_BE";
    case kPlCdr2Le: return "PL_CDR2_LE";
    default: return "";
  }
}

// ---- writer ----

CdrWriter::CdrWriter() {
  bytes_.reserve(256);
  bytes_ = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, no options
}

void CdrWriter::align(size_t alignment) {
  const size_t pad = (alignment - (bytes_.size() - 4) % alignment) % alignment;
  bytes_.resize(bytes_.size() + pad, 0);
}

void CdrWriter::write_string(std::string_view text) {
  if (text.size() >= std::numeric_limits<uint32_t>::max()) {
    fail("CDR writer: a string of {} bytes does not fit the uint32 length prefix", text.size());
  }
  write(static_cast<uint32_t>(text.size() + 1));
  bytes_.insert(bytes_.end(), text.begin(), text.end());
  bytes_.push_back(0);
}

void CdrWriter::write_length(size_t count, std::string_view what) {
  if (count > std::numeric_limits<uint32_t>::max()) {
    fail("CDR writer: {} has {} elements, more than the uint32 sequence length can say", what, count);
  }
  write(static_cast<uint32_t>(count));
}

std::vector<uint8_t> CdrWriter::finish() {
  bytes_.resize((bytes_.size() + 3) / 4 * 4, 0);  // rmw_cyclonedds pads every sample to 4 bytes
  std::vector<uint8_t> out = std::move(bytes_);
  bytes_.clear();
  return out;
}

// ---- reader ----

CdrReader::CdrReader(std::span<const uint8_t> message, std::string_view source) : bytes_(message), source_(source) {
  if (bytes_.size() < 4) {
    fail(fmt::format("expected the 4-byte encapsulation header (00 01 00 00 for CDR_LE), the message has only {} "
                     "byte{}",
                     bytes_.size(), bytes_.size() == 1 ? "" : "s"));
  }
  id_ = static_cast<uint16_t>(bytes_[0] << 8 | bytes_[1]);
  if (id_ != encapsulation::kCdrLe && id_ != encapsulation::kCdrBe) {
    const std::string_view kind = encapsulation::name(id_);
    if (kind.starts_with("PL_CDR_")) {
      fail(fmt::format("encapsulation {} (0x{:04x}, parameter-list CDR of mutable types) is not supported: expected "
                       "CDR_LE (00 01) or CDR_BE (00 00), the XCDR1 encoding ROS 2 uses",
                       kind, id_));
    }
    if (kind.find("CDR2") != std::string_view::npos) {
      fail(fmt::format("encapsulation {} (0x{:04x}, XCDR2) is not supported: expected CDR_LE (00 01) or CDR_BE "
                       "(00 00), the XCDR1 encoding ROS 2 uses",
                       kind, id_));
    }
    fail(fmt::format("unknown encapsulation {}0x{:04x} (bytes {:02x} {:02x}): expected CDR_LE (00 01) or CDR_BE (00 00)",
                     kind.empty() ? "" : fmt::format("{} ", kind), id_, bytes_[0], bytes_[1]));
  }
  // Bytes 2-3 are options (XCDR2 keeps the trailing padding count there); XCDR1 writers send zeros, and
  // rmw_cyclonedds does not look at them either.
  pos_ = 4;
  swap_ = big_endian() != (std::endian::native == std::endian::big);
}

std::string CdrReader::path() const {
  std::string out;
  for (const PathPart& part : path_) {
    if (part.name.empty()) {
      out += fmt::format("[{}]", part.index);
    } else {
      if (!out.empty()) out += '.';
      out += part.name;
    }
  }
  return out;
}

void CdrReader::fail(std::string_view what) const {
  const std::string where = path_.empty() ? (pos_ < 4 ? std::string("encapsulation header") : std::string("message"))
                                          : path();
  navee::fail("{}: {} at byte {}: {}", source_, where, pos_, what);
}

void CdrReader::fail_expected(size_t size, size_t pad, std::string_view what) const {
  const size_t left = remaining();
  fail(fmt::format("expected {} ({} byte{}{}), the message has only {} byte{} left (truncated, or not this type)", what,
                   size, size == 1 ? "" : "s", pad == 0 ? "" : fmt::format(" after {} alignment padding", pad), left,
                   left == 1 ? "" : "s"));
}

bool CdrReader::read_bool() {
  ensure(1, 1, "bool");
  const uint8_t v = bytes_[pos_];
  if (v > 1) fail(fmt::format("expected a bool (0 or 1), found {} (the layout does not match this type?)", v));
  ++pos_;
  return v == 1;
}

std::string CdrReader::read_string() {
  const uint32_t length = read<uint32_t>();
  if (length == 0) return {};  // tolerated: some writers send the empty string without its NUL
  if (length > remaining()) {
    pos_ -= 4;  // report the length prefix
    fail(fmt::format("expected a string of at most {} bytes (the bytes left), the length prefix says {} (with its "
                     "NUL)",
                     remaining() - 4, length));
  }
  const auto* begin = reinterpret_cast<const char*>(bytes_.data() + pos_);
  if (begin[length - 1] != '\0') {
    pos_ -= 4;
    fail(fmt::format("expected a NUL after the string's {} bytes (length prefix {}), found 0x{:02x}", length - 1,
                     length, static_cast<uint8_t>(begin[length - 1])));
  }
  std::string text(begin, length - 1);
  pos_ += length;
  return text;
}

uint32_t CdrReader::read_length(size_t min_element_bytes) {
  const uint32_t count = read<uint32_t>();
  if (min_element_bytes > 0 && uint64_t{count} * min_element_bytes > remaining()) {
    pos_ -= 4;
    const size_t left = remaining() - 4;
    fail(fmt::format("expected a sequence length of at most {} ({} bytes left, at least {} per element), found {}",
                     left / min_element_bytes, left, min_element_bytes, count));
  }
  return count;
}

}  // namespace navee::ros
