#pragma once
// TFRecord files (TensorFlow's record framing; the Waymo Open Dataset ships its frames in them): records
// back to back with no file header, each, little-endian,
//   uint64 length | uint32 masked_crc32c(the 8 length bytes) | data[length] | uint32 masked_crc32c(data)
// where crc32c is the Castagnoli CRC (reflected polynomial 0x82F63B78) and the mask is
// ((crc >> 15) | (crc << 17)) + 0xa282ead8.
//
// The reader streams: it holds one record at a time, so a 1 GB segment file is never loaded whole. Both
// CRCs are checked. A bad CRC or a truncated record throws navee::Error naming the file, the record's
// index and its byte offset; with `skip_bad` it is recorded as a warning instead and reading goes on at
// the next record (after a bad length CRC the length cannot be trusted, so the reader scans forward for
// the next position where a whole record checks out).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

// CRC32C of `data`, continuing from `crc` (the value returned for the bytes before; 0 to start).
uint32_t crc32c(std::string_view data, uint32_t crc = 0);
uint32_t mask_crc32c(uint32_t crc);
// One record in TFRecord framing (writers, tests, fixture tools).
std::string tfrecord_frame(std::string_view data);

struct TfRecordOptions {
  bool skip_bad = false;  // a bad or truncated record becomes a warning (TfRecordReader::warnings)
};

// A record passed over with skip_bad: its index among the records framed so far, where it starts, and
// what was wrong with it (the error text without skip_bad is where(index, offset) + ": " + what).
struct TfRecordWarning {
  int64_t index = 0;
  uint64_t offset = 0;
  std::string what;  // "data CRC mismatch (stored 0x..., computed 0x...) ..."
};

class TfRecordReader {
 public:
  explicit TfRecordReader(const std::filesystem::path& path, TfRecordOptions options = {});
  // Bytes already in memory (tests, fuzzing), not copied: `bytes` must outlive the reader. `name`
  // stands for the file in messages.
  TfRecordReader(std::string_view bytes, std::string name, TfRecordOptions options = {});
  ~TfRecordReader();
  TfRecordReader(TfRecordReader&&) noexcept;
  TfRecordReader& operator=(TfRecordReader&&) noexcept;

  // Reads the next good record's data into `data`; false at the end of the file.
  bool next(std::string& data);

  const std::string& name() const { return name_; }
  uint64_t file_size() const;
  uint64_t position() const { return position_; }            // bytes consumed so far (progress)
  uint64_t record_offset() const { return record_offset_; }  // where the record last returned starts
  int64_t record_index() const { return index_ - 1; }        // its index among the records framed so far
  const std::vector<TfRecordWarning>& warnings() const { return warnings_; }

  // Where a message about the record at `offset` starts: "FILE: record 3 at byte offset 12345".
  std::string where(int64_t index, uint64_t offset) const;

  class Source;  // where the bytes come from (a file or memory): defined in src/io/tfrecord.cpp

 private:
  bool read_at(uint64_t offset, void* out, size_t n);
  void bad(uint64_t offset, const std::string& what);
  bool resynchronise(uint64_t from);

  std::unique_ptr<Source> source_;
  std::string name_;
  TfRecordOptions options_;
  uint64_t position_ = 0, record_offset_ = 0;
  int64_t index_ = 0;
  std::vector<TfRecordWarning> warnings_;
};

}  // namespace navee
