// GGUF v3 writer. The image is produced by one serializer that feeds a sink, so that to_bytes() (tests,
// fuzz seeds) and write() (multi-gigabyte quantized models) share the layout code and write() never holds a
// second copy of the tensor data in memory.

#include "shared_rules.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>

#include <bit>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <functional>
#include <sys/stat.h>
#include <unistd.h>

namespace navee::gguf {

namespace {

static_assert(std::endian::native == std::endian::little, "GGUF is little-endian; big-endian hosts are not supported");

constexpr uint32_t kWrittenVersion = 3;

using Sink = std::function<void(std::span<const std::byte>)>;

class Encoder {
 public:
  explicit Encoder(const Sink& sink) : sink_(sink) {}

  template <typename T>
  void scalar(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::byte buf[sizeof(T)];
    std::memcpy(buf, &v, sizeof(T));
    put({buf, sizeof(T)});
  }
  void string(std::string_view s) {
    scalar<uint64_t>(s.size());
    put(std::as_bytes(std::span(s.data(), s.size())));
  }
  void pad_to(size_t alignment) {
    static constexpr std::byte zeros[256] = {};
    while (written_ % alignment != 0) put({zeros, std::min(alignment - written_ % alignment, sizeof(zeros))});
  }
  void put(std::span<const std::byte> b) {
    if (!b.empty()) sink_(b);
    written_ += b.size();
  }

  void value(std::string_view key, const Value& v) {
    std::visit(
        [&](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, std::string>) {
            string(x);
          } else if constexpr (std::is_same_v<T, Array>) {
            scalar<uint32_t>(static_cast<uint32_t>(x.element_type));
            scalar<uint64_t>(x.items.size());
            for (size_t i = 0; i < x.items.size(); ++i) {
              if (x.items[i].type() != x.element_type)
                fail("gguf writer: metadata key '{}': array item {} has type {}, expected the array's type {}", key,
                     i, value_type_name(x.items[i].type()), value_type_name(x.element_type));
              value(key, x.items[i]);
            }
          } else if constexpr (std::is_same_v<T, bool>) {
            scalar<uint8_t>(x ? 1 : 0);
          } else {
            scalar<T>(x);
          }
        },
        v.data);
  }

 private:
  const Sink& sink_;
  size_t written_ = 0;
};

size_t alignment_of(const std::vector<std::pair<std::string, Value>>& metadata) {
  for (const auto& [key, value] : metadata) {
    if (key != "general.alignment") continue;
    const auto* a = std::get_if<uint32_t>(&value.data);
    if (a == nullptr)
      fail("gguf writer: metadata key 'general.alignment': type {}, expected u32", value_type_name(value.type()));
    if (*a == 0 || !std::has_single_bit(*a))
      fail("gguf writer: metadata key 'general.alignment': value {}, expected a non-zero power of two", *a);
    return *a;
  }
  return kDefaultAlignment;
}

}  // namespace

void Writer::set(std::string key, Value value) {
  for (auto& [k, v] : metadata_) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  metadata_.emplace_back(std::move(key), std::move(value));
}

size_t Writer::checked_tensor_bytes(const std::string& name, const std::vector<int64_t>& ne, DType type) const {
  if (name.empty() || name.size() > detail::kMaxTensorNameBytes)
    fail("gguf writer: tensor '{}': name must be 1..{} bytes, found {}", name, detail::kMaxTensorNameBytes,
         name.size());
  for (const Tensor& t : tensors_)
    if (t.name == name) fail("gguf writer: tensor '{}' added twice", name);
  if (ne.empty() || ne.size() > static_cast<size_t>(kMaxDims))
    fail("gguf writer: tensor '{}': {} dimensions, expected 1..{}", name, ne.size(), kMaxDims);
  const auto info = dtype_info(static_cast<uint32_t>(type));
  if (!info) fail("gguf writer: tensor '{}': unknown type id {}", name, static_cast<uint32_t>(type));
  int64_t rows = 1;
  for (size_t i = 0; i < ne.size(); ++i) {
    if (ne[i] < 0) fail("gguf writer: tensor '{}': ne[{}] is {}, expected >= 0", name, i, ne[i]);
    if (i > 0 && __builtin_mul_overflow(rows, ne[i], &rows))
      fail("gguf writer: tensor '{}': shape {} overflows int64", name, detail::shape_text(ne));
  }
  if (ne[0] % info->block_elems != 0)
    fail("gguf writer: tensor '{}': ne[0] = {} is not a multiple of {}, the block size of {}", name, ne[0],
         info->block_elems, info->name);
  size_t expected = 0;
  if (__builtin_mul_overflow(dtype_row_bytes(type, ne[0]), static_cast<size_t>(rows), &expected))
    fail("gguf writer: tensor '{}': {} {} does not fit in memory", name, info->name, detail::shape_text(ne));
  return expected;
}

void Writer::add_tensor(std::string name, std::vector<int64_t> ne, DType type, std::span<const std::byte> data) {
  const size_t expected = checked_tensor_bytes(name, ne, type);
  if (data.size() != expected)
    fail("gguf writer: tensor '{}': {} bytes of data, expected {} for {} {}", name, data.size(), expected,
         dtype_name(type), detail::shape_text(ne));
  tensors_.push_back(Tensor{std::move(name), std::move(ne), type, expected, {data.begin(), data.end()}, {}});
}

void Writer::add_tensor_source(std::string name, std::vector<int64_t> ne, DType type, TensorFill fill) {
  if (!fill) fail("gguf writer: tensor '{}': empty fill function", name);
  const size_t expected = checked_tensor_bytes(name, ne, type);
  tensors_.push_back(Tensor{std::move(name), std::move(ne), type, expected, {}, std::move(fill)});
}

namespace {

void serialize(const std::vector<std::pair<std::string, Value>>& metadata, const auto& tensors, const Sink& sink) {
  const size_t alignment = alignment_of(metadata);
  Encoder e(sink);
  e.scalar<uint32_t>(kMagic);
  e.scalar<uint32_t>(kWrittenVersion);
  e.scalar<uint64_t>(tensors.size());
  e.scalar<uint64_t>(metadata.size());
  for (const auto& [key, value] : metadata) {
    e.string(key);
    e.scalar<uint32_t>(static_cast<uint32_t>(value.type()));
    e.value(key, value);
  }
  uint64_t offset = 0;  // each tensor starts aligned, relative to the data section
  for (const auto& t : tensors) {
    e.string(t.name);
    e.scalar<uint32_t>(static_cast<uint32_t>(t.ne.size()));
    for (int64_t d : t.ne) e.scalar<int64_t>(d);
    e.scalar<uint32_t>(static_cast<uint32_t>(t.type));
    e.scalar<uint64_t>(offset);
    offset += (t.nbytes + alignment - 1) / alignment * alignment;
  }
  e.pad_to(alignment);
  std::vector<std::byte> scratch;  // one source tensor at a time; reused, so peak memory is the largest
  for (const auto& t : tensors) {
    if (t.fill) {
      scratch.assign(t.nbytes, std::byte{0});
      t.fill(std::span<std::byte>(scratch));
      e.put(scratch);
    } else {
      e.put(t.data);
    }
    e.pad_to(alignment);
  }
}

// A temporary file beside the destination that is removed unless commit() renamed it into place.
class TempFile {
 public:
  explicit TempFile(const std::filesystem::path& dest) : dest_(dest) {
    std::string pattern = dest.string() + ".tmp-XXXXXX";
    fd_ = ::mkstemp(pattern.data());
    if (fd_ < 0) fail("{}: cannot create a temporary file beside it: {}", dest.string(), std::strerror(errno));
    tmp_ = pattern;
    ::fchmod(fd_, 0644);  // mkstemp makes it 0600; a model file is meant to be shared
  }
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(tmp_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  void write(std::span<const std::byte> b) {
    while (!b.empty()) {
      const ssize_t n = ::write(fd_, b.data(), b.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("{}: write failed: {}", dest_.string(), std::strerror(errno));
      b = b.subspan(static_cast<size_t>(n));
    }
  }
  void commit() {
    if (::fsync(fd_) != 0) fail("{}: fsync failed: {}", dest_.string(), std::strerror(errno));
    const int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) fail("{}: close failed: {}", dest_.string(), std::strerror(errno));
    if (::rename(tmp_.c_str(), dest_.c_str()) != 0)
      fail("{}: cannot rename the temporary file into place: {}", dest_.string(), std::strerror(errno));
    committed_ = true;
  }

 private:
  std::filesystem::path dest_;
  std::string tmp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Small writes (metadata fields) are gathered so that the file sees few system calls.
class BufferedFile {
 public:
  explicit BufferedFile(TempFile& f) : f_(f) {}
  void put(std::span<const std::byte> b) {
    if (buf_.size() + b.size() > kCapacity) flush();
    if (b.size() >= kCapacity) {
      f_.write(b);
    } else {
      buf_.insert(buf_.end(), b.begin(), b.end());
    }
  }
  void flush() {
    f_.write(buf_);
    buf_.clear();
  }

 private:
  static constexpr size_t kCapacity = size_t{1} << 20;
  TempFile& f_;
  std::vector<std::byte> buf_;
};

}  // namespace

void Writer::write(const std::filesystem::path& path) const {
  TempFile tmp(path);
  BufferedFile out(tmp);
  serialize(metadata_, tensors_, [&](std::span<const std::byte> b) { out.put(b); });
  out.flush();
  tmp.commit();
}

std::vector<std::byte> Writer::to_bytes() const {
  std::vector<std::byte> bytes;
  serialize(metadata_, tensors_, [&](std::span<const std::byte> b) { bytes.insert(bytes.end(), b.begin(), b.end()); });
  return bytes;
}

}  // namespace navee::gguf
