#pragma once
// Pieces shared by the rosbag2 readers and writers (src/ros/bag_*.cpp): CRC32, chunk (de)compression,
// random-access byte sources and the per-format factories behind BagReader::open/BagWriter::create.

#include <navee/ros/bag.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::ros::detail {

// CRC-32 (IEEE 802.3, reflected, as zlib and MCAP use it). crc32_update starts from and returns the
// un-inverted state: crc32_final(crc32_update(kCrc32Init, bytes)) == crc32(bytes).
inline constexpr uint32_t kCrc32Init = 0xFFFFFFFFU;
uint32_t crc32_update(uint32_t state, std::span<const uint8_t> bytes);
inline uint32_t crc32_final(uint32_t state) { return state ^ 0xFFFFFFFFU; }
inline uint32_t crc32(std::span<const uint8_t> bytes) { return crc32_final(crc32_update(kCrc32Init, bytes)); }

// Decompresses one zstd or lz4-frame payload that must give exactly `expected_size` bytes; the output
// grows with what the data really expands to, so a bogus huge expected_size costs nothing. `where`
// prefixes the error ("file: chunk at offset N").
std::vector<uint8_t> zstd_decompress(std::span<const uint8_t> in, uint64_t expected_size, const std::string& where);
std::vector<uint8_t> lz4_decompress(std::span<const uint8_t> in, uint64_t expected_size, const std::string& where);
std::vector<uint8_t> zstd_compress(std::span<const uint8_t> in);
std::vector<uint8_t> lz4_compress(std::span<const uint8_t> in);

// Random access to the bytes of one file (pread) or of a buffer; read() throws navee::Error on a short
// read (callers bounds-check against size() first).
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual uint64_t size() const = 0;
  virtual void read(uint64_t offset, std::span<uint8_t> out) const = 0;
  const std::string& name() const { return name_; }

 protected:
  explicit ByteSource(std::string name) : name_(std::move(name)) {}

 private:
  std::string name_;
};
std::unique_ptr<ByteSource> open_file_source(const std::filesystem::path& path);
std::unique_ptr<ByteSource> memory_source(std::span<const uint8_t> bytes, std::string name);

std::unique_ptr<BagReader> open_mcap_reader(std::unique_ptr<ByteSource> source);
std::unique_ptr<BagReader> open_sqlite_reader(const std::filesystem::path& path);
std::unique_ptr<BagReader> open_folder_reader(const std::filesystem::path& folder);

std::unique_ptr<BagWriter> create_mcap_writer(const std::filesystem::path& path, BagCompression compression,
                                              size_t chunk_bytes);
std::unique_ptr<BagWriter> create_sqlite_writer(const std::filesystem::path& path, size_t batch_bytes);

// The metadata YAML rosbag2 (Humble, version 5) writes for a bag of one file: what the db3 writer stores in
// its metadata table.
struct BagFileSummary {
  std::string storage_identifier;  // "sqlite3" or "mcap"
  std::string relative_path;       // the file's name
  std::vector<BagTopic> topics;    // with message counts
  int64_t starting_time_ns = 0;
  int64_t duration_ns = 0;
  uint64_t message_count = 0;
};
std::string rosbag2_metadata_yaml(const BagFileSummary& summary);

}  // namespace navee::ros::detail
