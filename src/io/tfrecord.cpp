// Streaming TFRecord reader (include/navee/io/tfrecord.hpp). One record is held at a time; the file is
// read through an ifstream, positioned explicitly only where the reader jumps (after a bad record).

#include <navee/io/tfrecord.hpp>

#include <navee/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <system_error>

namespace navee {
namespace {

constexpr uint64_t kHeaderBytes = 12;  // uint64 length + uint32 masked CRC of it
constexpr uint64_t kFooterBytes = 4;   // uint32 masked CRC of the data

uint64_t le64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

uint32_t le32(const unsigned char* p) { return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24; }

uint32_t masked_crc(const void* p, size_t n) {
  return mask_crc32c(crc32c(std::string_view(static_cast<const char*>(p), n)));
}

}  // namespace

class TfRecordReader::Source {
 public:
  virtual ~Source() = default;
  virtual bool read(uint64_t offset, void* out, size_t n) = 0;  // false when fewer than n bytes are there
  uint64_t size = 0;
};

namespace {

class FileSource final : public TfRecordReader::Source {
 public:
  explicit FileSource(const std::filesystem::path& path) : in_(path, std::ios::binary) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(path, ec);
    if (!in_ || ec) fail("{}: cannot open the TFRecord file{}", path.string(), ec ? ": " + ec.message() : std::string());
    size = bytes;
  }
  bool read(uint64_t offset, void* out, size_t n) override {
    if (offset != at_) {
      in_.clear();
      in_.seekg(static_cast<std::streamoff>(offset));
      at_ = offset;
    }
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
    const auto got = static_cast<uint64_t>(in_.gcount());
    at_ += got;
    return got == n;
  }

 private:
  std::ifstream in_;
  uint64_t at_ = 0;
};

class MemorySource final : public TfRecordReader::Source {
 public:
  explicit MemorySource(std::string_view bytes) : bytes_(bytes) { size = bytes.size(); }
  bool read(uint64_t offset, void* out, size_t n) override {
    if (offset > bytes_.size() || n > bytes_.size() - offset) return false;
    if (n > 0) std::memcpy(out, bytes_.data() + offset, n);
    return true;
  }

 private:
  std::string_view bytes_;
};

}  // namespace

TfRecordReader::TfRecordReader(const std::filesystem::path& path, TfRecordOptions options)
    : source_(std::make_unique<FileSource>(path)), name_(path.string()), options_(options) {}

TfRecordReader::TfRecordReader(std::string_view bytes, std::string name, TfRecordOptions options)
    : source_(std::make_unique<MemorySource>(bytes)), name_(std::move(name)), options_(options) {}

TfRecordReader::~TfRecordReader() = default;
TfRecordReader::TfRecordReader(TfRecordReader&&) noexcept = default;
TfRecordReader& TfRecordReader::operator=(TfRecordReader&&) noexcept = default;

uint64_t TfRecordReader::file_size() const { return source_->size; }

std::string TfRecordReader::where(int64_t index, uint64_t offset) const {
  return fmt::format("{}: record {} at byte offset {}", name_, index, offset);
}

bool TfRecordReader::read_at(uint64_t offset, void* out, size_t n) {
  if (!source_->read(offset, out, n)) {
    // The size was checked against the file's size on open: a short read means the file shrank.
    fail("{}: read of {} bytes at byte offset {} failed (the file is {} bytes; did it change while being read?)", name_, n,
         offset, source_->size);
  }
  return true;
}

void TfRecordReader::bad(uint64_t offset, const std::string& what) {
  if (!options_.skip_bad) fail("{}: {}", where(index_, offset), what);
  warnings_.push_back({index_, offset, what});
}

// After a bad length CRC: the first offset at or after `from` where a whole record (both CRCs) checks
// out. The length CRCs are tested over a sliding window (one 8-byte CRC per byte position), the data
// CRC only where a length passes (a chance of 2^-32 per position in random bytes), in blocks, so that a
// chance length near the file's size does not allocate that much.
bool TfRecordReader::resynchronise(uint64_t from) {
  const uint64_t size = source_->size;
  constexpr uint64_t kWindow = 1 << 16;
  std::string window, block;
  const auto data_crc_ok = [&](uint64_t at, uint64_t length) {
    uint32_t crc = 0;
    for (uint64_t done = 0; done < length;) {
      const uint64_t n = std::min<uint64_t>(kWindow, length - done);
      block.resize(n);
      read_at(at + done, block.data(), n);
      crc = crc32c(block, crc);
      done += n;
    }
    unsigned char footer[kFooterBytes];
    read_at(at + length, footer, sizeof footer);
    return mask_crc32c(crc) == le32(footer);
  };
  for (uint64_t start = from; start < size && size - start >= kHeaderBytes + kFooterBytes; start += kWindow) {
    const uint64_t n = std::min(kWindow + kHeaderBytes - 1, size - start);
    window.resize(n);
    read_at(start, window.data(), n);
    const auto* w = reinterpret_cast<const unsigned char*>(window.data());
    for (uint64_t i = 0; i < kWindow && i + kHeaderBytes <= n; ++i) {
      const uint64_t at = start + i;
      if (size - at < kHeaderBytes + kFooterBytes) break;
      if (masked_crc(w + i, 8) != le32(w + i + 8)) continue;
      const uint64_t length = le64(w + i);
      if (length > size - at - kHeaderBytes - kFooterBytes) continue;
      if (!data_crc_ok(at + kHeaderBytes, length)) continue;
      position_ = at;
      return true;
    }
  }
  position_ = size;
  return false;
}

bool TfRecordReader::next(std::string& data) {
  const uint64_t size = source_->size;
  while (position_ < size) {
    const uint64_t offset = position_;
    const uint64_t left = size - offset;
    if (left < kHeaderBytes) {
      bad(offset, fmt::format("truncated record: its header needs {} bytes, the file ends {} bytes after its start", kHeaderBytes,
                              left));
      position_ = size;
      return false;
    }
    unsigned char header[kHeaderBytes];
    read_at(offset, header, sizeof header);
    const uint64_t length = le64(header);
    const uint32_t stored_length_crc = le32(header + 8), length_crc = masked_crc(header, 8);
    if (stored_length_crc != length_crc) {
      const std::string what = fmt::format("length CRC mismatch (stored 0x{:08x}, computed 0x{:08x}): the file is corrupt or not a TFRecord file",
                                           stored_length_crc, length_crc);
      if (!options_.skip_bad) bad(offset, what);  // throws
      const bool found = resynchronise(offset + 1);
      bad(offset, found ? fmt::format("{}; skipped {} bytes to the next good record at byte offset {}", what, position_ - offset, position_)
                        : fmt::format("{}; no good record after it, the last {} bytes skipped", what, size - offset));
      ++index_;
      continue;
    }
    if (left < kHeaderBytes + kFooterBytes || length > left - kHeaderBytes - kFooterBytes) {
      const std::string needed = length <= UINT64_MAX - kHeaderBytes - kFooterBytes
                                     ? std::to_string(length + kHeaderBytes + kFooterBytes)
                                     : "more than 2^64";
      bad(offset, fmt::format("truncated record: its length {} needs {} bytes with the header and the data CRC, the file ends {} "
                              "bytes after its start",
                              length, needed, left));
      position_ = size;
      return false;
    }
    data.resize(length);
    read_at(offset + kHeaderBytes, data.data(), length);
    unsigned char footer[kFooterBytes];
    read_at(offset + kHeaderBytes + length, footer, sizeof footer);
    position_ = offset + kHeaderBytes + length + kFooterBytes;
    const uint32_t stored = le32(footer), computed = masked_crc(data.data(), length);
    if (stored != computed) {
      bad(offset, fmt::format("data CRC mismatch (stored 0x{:08x}, computed 0x{:08x}) over its {} data bytes: the record is corrupt",
                              stored, computed, length));
      ++index_;
      continue;
    }
    record_offset_ = offset;
    ++index_;
    return true;
  }
  return false;
}

}  // namespace navee
