// BagReader::open / BagWriter::create (format by magic bytes), CRC-32, zstd and lz4-frame chunk payloads,
// and the byte sources the MCAP reader streams from.

#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "ros/bag_internal.hpp"

namespace navee::ros {

BagReader::~BagReader() = default;
BagWriter::~BagWriter() = default;

namespace {

constexpr std::array<uint8_t, 8> kMcapMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};

}  // namespace

std::unique_ptr<BagReader> BagReader::open(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return detail::open_folder_reader(path);
  if (path.filename() == "metadata.yaml") return detail::open_folder_reader(path.parent_path());
  auto source = detail::open_file_source(path);
  std::array<uint8_t, 16> head{};
  const auto n = static_cast<size_t>(std::min<uint64_t>(source->size(), head.size()));
  source->read(0, std::span(head).first(n));
  if (n >= kMcapMagic.size() && std::equal(kMcapMagic.begin(), kMcapMagic.end(), head.begin()))
    return detail::open_mcap_reader(std::move(source));
  if (n == kSqliteMagic.size() && std::memcmp(head.data(), kSqliteMagic.data(), n) == 0)
    return detail::open_sqlite_reader(path);
  if (n >= 4 && head[0] == 0x28 && head[1] == 0xB5 && head[2] == 0x2F && head[3] == 0xFD)
    fail("{}: a zstd-compressed file (rosbag2 file compression); decompress it first (zstd -d)", path.string());
  fail("{}: not a rosbag2 file: expected the MCAP magic (89 'MCAP0' 0D 0A) or 'SQLite format 3' in the first bytes",
       path.string());
}

std::unique_ptr<BagReader> BagReader::open_mcap(std::span<const uint8_t> bytes, std::string name) {
  return detail::open_mcap_reader(detail::memory_source(bytes, std::move(name)));
}

std::unique_ptr<BagWriter> BagWriter::create(const std::filesystem::path& path, BagFormat format,
                                             BagCompression compression, size_t chunk_bytes) {
  if (chunk_bytes == 0) fail("{}: chunk_bytes must be > 0", path.string());
  if (format == BagFormat::mcap) return detail::create_mcap_writer(path, compression, chunk_bytes);
  if (compression != BagCompression::none)
    fail("{}: a sqlite3 bag is written uncompressed (chunk compression is an MCAP feature)", path.string());
  return detail::create_sqlite_writer(path, chunk_bytes);
}

namespace detail {

namespace {

// Slicing-by-8 tables, computed at compile time.
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (size_t s = 1; s < 8; ++s)
    for (uint32_t i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFU];
  return t;
}
constexpr CrcTables kCrcTables = make_crc_tables();

}  // namespace

uint32_t crc32_update(uint32_t c, std::span<const uint8_t> bytes) {
  const uint8_t* p = bytes.data();
  size_t n = bytes.size();
  const auto& t = kCrcTables;
  while (n >= 8) {
    const uint32_t a = c ^ (uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24);
    c = t[7][a & 0xFFU] ^ t[6][(a >> 8) & 0xFFU] ^ t[5][(a >> 16) & 0xFFU] ^ t[4][a >> 24] ^ t[3][p[4]] ^
        t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) c = t[0][(c ^ *p++) & 0xFFU] ^ (c >> 8);
  return c;
}

namespace {

// Output buffer of a streaming decompression: starts small and doubles up to `expected`, so memory follows
// what the input really produces.
struct GrowingOutput {
  std::vector<uint8_t> bytes;
  size_t used = 0;
  uint64_t expected;
  GrowingOutput(uint64_t expected_size, size_t compressed_size) : expected(expected_size) {
    const uint64_t first = std::max<uint64_t>(uint64_t{compressed_size} * 4, 1U << 16);
    bytes.resize(static_cast<size_t>(std::min(expected, first)));
  }
  bool full() const { return used == bytes.size(); }
  bool can_grow() const { return bytes.size() < expected; }
  void grow() { bytes.resize(static_cast<size_t>(std::min<uint64_t>(expected, uint64_t{bytes.size()} * 2 + 1))); }
};

// The largest chunk payload the reader inflates (a sane recording uses chunks of a few MiB).
constexpr uint64_t kMaxUncompressed = uint64_t{1} << 30;

void check_expected(uint64_t expected, const std::string& where) {
  if (expected > kMaxUncompressed)
    fail("{}: uncompressed_size {} is beyond the reader's limit of {} bytes per chunk", where, expected, kMaxUncompressed);
}

struct ZstdDctx {
  ZSTD_DCtx* ctx = ZSTD_createDCtx();
  ~ZstdDctx() { ZSTD_freeDCtx(ctx); }
  ZstdDctx() = default;
  ZstdDctx(const ZstdDctx&) = delete;
  ZstdDctx& operator=(const ZstdDctx&) = delete;
};

struct Lz4Dctx {
  LZ4F_dctx* ctx = nullptr;
  Lz4Dctx() {
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) ctx = nullptr;
  }
  ~Lz4Dctx() {
    if (ctx != nullptr) LZ4F_freeDecompressionContext(ctx);
  }
  Lz4Dctx(const Lz4Dctx&) = delete;
  Lz4Dctx& operator=(const Lz4Dctx&) = delete;
};

}  // namespace

std::vector<uint8_t> zstd_decompress(std::span<const uint8_t> in, uint64_t expected, const std::string& where) {
  check_expected(expected, where);
  ZstdDctx d;
  if (d.ctx == nullptr) fail("{}: cannot create a zstd decompression context", where);
  GrowingOutput out(expected, in.size());
  ZSTD_inBuffer src{in.data(), in.size(), 0};
  size_t hint = 1;  // 0 once a frame is complete (and all its output is out)
  while (src.pos < src.size || hint != 0) {
    uint8_t extra = 0;
    const bool probing = out.full() && !out.can_grow();  // at the stated size: any more output is an error
    if (out.full() && !probing) out.grow();
    ZSTD_outBuffer dst = probing ? ZSTD_outBuffer{&extra, 1, 0} : ZSTD_outBuffer{out.bytes.data(), out.bytes.size(), out.used};
    const size_t in_before = src.pos;
    const size_t out_before = dst.pos;
    hint = ZSTD_decompressStream(d.ctx, &dst, &src);
    if (ZSTD_isError(hint)) fail("{}: zstd data is corrupt: {}", where, ZSTD_getErrorName(hint));
    if (probing && dst.pos > 0) fail("{}: zstd data decompresses to more than uncompressed_size {}", where, expected);
    if (!probing) out.used = dst.pos;
    if (dst.pos == out_before && src.pos == in_before && hint != 0) {
      if (src.pos == src.size) fail("{}: zstd data ends inside a frame (after {} bytes of output)", where, out.used);
      fail("{}: zstd decompression makes no progress", where);
    }
  }
  if (out.used != expected)
    fail("{}: zstd data decompresses to {} bytes, uncompressed_size says {}", where, out.used, expected);
  out.bytes.resize(out.used);
  return std::move(out.bytes);
}

std::vector<uint8_t> lz4_decompress(std::span<const uint8_t> in, uint64_t expected, const std::string& where) {
  check_expected(expected, where);
  Lz4Dctx d;
  if (d.ctx == nullptr) fail("{}: cannot create an lz4 decompression context", where);
  GrowingOutput out(expected, in.size());
  size_t pos = 0;
  size_t hint = 1;  // 0 once a frame is complete (and all its output is out)
  while (pos < in.size() || hint != 0) {
    uint8_t extra = 0;
    const bool probing = out.full() && !out.can_grow();  // at the stated size: any more output is an error
    if (out.full() && !probing) out.grow();
    uint8_t* dst = probing ? &extra : out.bytes.data() + out.used;
    size_t dst_size = probing ? 1 : out.bytes.size() - out.used;
    size_t src_size = in.size() - pos;
    hint = LZ4F_decompress(d.ctx, dst, &dst_size, in.data() + pos, &src_size, nullptr);
    if (LZ4F_isError(hint)) fail("{}: lz4 frame is corrupt: {}", where, LZ4F_getErrorName(hint));
    if (probing && dst_size > 0) fail("{}: lz4 data decompresses to more than uncompressed_size {}", where, expected);
    if (!probing) out.used += dst_size;
    pos += src_size;
    if (dst_size == 0 && src_size == 0 && hint != 0) {
      if (pos == in.size()) fail("{}: lz4 data ends inside a frame (after {} bytes of output)", where, out.used);
      fail("{}: lz4 decompression makes no progress", where);
    }
  }
  if (out.used != expected)
    fail("{}: lz4 data decompresses to {} bytes, uncompressed_size says {}", where, out.used, expected);
  out.bytes.resize(out.used);
  return std::move(out.bytes);
}

std::vector<uint8_t> zstd_compress(std::span<const uint8_t> in) {
  std::vector<uint8_t> out(ZSTD_compressBound(in.size()));
  const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 1);
  if (ZSTD_isError(n)) fail("zstd compression failed: {}", ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<uint8_t> lz4_compress(std::span<const uint8_t> in) {
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();
  std::vector<uint8_t> out(LZ4F_compressFrameBound(in.size(), &prefs));
  const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
  if (LZ4F_isError(n)) fail("lz4 compression failed: {}", LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

namespace {

class FileSource final : public ByteSource {
 public:
  explicit FileSource(const std::filesystem::path& path) : ByteSource(path.string()) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) fail("{}: cannot open: {}", name(), std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      fail("{}: not a regular file", name());
    }
    size_ = static_cast<uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  uint64_t size() const override { return size_; }
  void read(uint64_t offset, std::span<uint8_t> out) const override {
    size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("{}: read error at offset {}: {}", name(), offset + done, std::strerror(errno));
      if (n == 0) fail("{}: file ends at offset {} (it shrank while being read?)", name(), offset + done);
      done += static_cast<size_t>(n);
    }
  }

 private:
  int fd_ = -1;
  uint64_t size_ = 0;
};

class MemorySource final : public ByteSource {
 public:
  MemorySource(std::span<const uint8_t> bytes, std::string name) : ByteSource(std::move(name)), bytes_(bytes) {}
  uint64_t size() const override { return bytes_.size(); }
  void read(uint64_t offset, std::span<uint8_t> out) const override {
    if (offset > bytes_.size() || out.size() > bytes_.size() - offset)
      fail("{}: read of {} bytes at offset {} is beyond the end ({} bytes)", name(), out.size(), offset, bytes_.size());
    std::copy_n(bytes_.begin() + static_cast<std::ptrdiff_t>(offset), out.size(), out.begin());
  }

 private:
  std::span<const uint8_t> bytes_;
};

}  // namespace

std::unique_ptr<ByteSource> open_file_source(const std::filesystem::path& path) {
  return std::make_unique<FileSource>(path);
}
std::unique_ptr<ByteSource> memory_source(std::span<const uint8_t> bytes, std::string name) {
  return std::make_unique<MemorySource>(bytes, std::move(name));
}

}  // namespace detail
}  // namespace navee::ros
