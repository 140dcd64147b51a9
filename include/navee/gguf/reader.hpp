#pragma once
// Validating GGUF reader (versions 2 and 3) over a read-only memory map.
//
// Every offset, size, dimension, count and type is checked against the file before it is used; a bad file
// throws navee::Error naming the file, the field or tensor, and what was expected. Tensor data is never
// copied or touched at open: pages are read by the kernel only when a tensor is first used, so decoder
// blocks deeper than the deepest exit in use are never read from disk.

#include <navee/core/dtype.hpp>
#include <navee/gguf/value.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace navee {
class MappedFile;
}

namespace navee::gguf {

inline constexpr uint32_t kMagic = 0x46554747;  // "GGUF" little-endian
inline constexpr size_t kDefaultAlignment = 32;
inline constexpr int kMaxDims = 4;

struct TensorInfo {
  std::string name;
  std::vector<int64_t> ne;  // ggml order: ne[0] is the innermost (contiguous) dimension
  DType type = DType::F32;
  uint64_t offset = 0;      // from the start of the data section
  size_t nbytes = 0;
  int64_t n_elements() const;
  int64_t rows() const;     // product of ne[1..]
  std::string shape_string() const;  // "[256, 1024]"
};

struct ReadLimits {
  // Refuse files that declare more than this, before allocating anything for them.
  uint64_t max_string_bytes = uint64_t{1} << 30;
  uint64_t max_array_items = uint64_t{1} << 28;
  // All array items of all keys together. Each item costs sizeof(Value) (~40 bytes) in memory however small
  // its encoding, so this bounds what a hostile file can make the reader allocate. Real vocabularies need
  // a few million.
  uint64_t max_total_array_items = uint64_t{1} << 24;
  uint64_t max_tensors = uint64_t{1} << 20;
  uint64_t max_metadata = uint64_t{1} << 20;
  int max_array_depth = 8;
};

class Reader {
 public:
  // Opens and validates `path`. Throws navee::Error on any defect.
  static std::shared_ptr<const Reader> open(const std::filesystem::path& path, const ReadLimits& limits = {});
  // Validates an in-memory image (fuzzing, tests). The bytes must outlive the reader.
  static std::shared_ptr<const Reader> from_bytes(std::span<const std::byte> bytes, std::string display_name,
                                                  const ReadLimits& limits = {});

  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& display_name() const { return name_; }  // the path, for error messages
  uint32_t version() const { return version_; }
  size_t alignment() const { return alignment_; }
  uint64_t data_offset() const { return data_offset_; }
  size_t file_size() const { return bytes_.size(); }

  // Metadata in file order.
  const std::vector<std::pair<std::string, Value>>& metadata() const { return metadata_; }
  const Value* find(std::string_view key) const;

  // Typed look-ups. get_* return nullopt when absent and throw when present with an unusable type;
  // require_* also throw when absent. Messages name the key and the expected type.
  std::optional<int64_t> get_int(std::string_view key) const;
  std::optional<double> get_float(std::string_view key) const;
  std::optional<bool> get_bool(std::string_view key) const;
  std::optional<std::string> get_string(std::string_view key) const;
  const Array* get_array(std::string_view key) const;
  int64_t require_int(std::string_view key) const;
  double require_float(std::string_view key) const;
  std::string require_string(std::string_view key) const;
  const Array& require_array(std::string_view key) const;

  const std::vector<TensorInfo>& tensors() const { return tensors_; }
  const TensorInfo* find_tensor(std::string_view name) const;
  const TensorInfo& require_tensor(std::string_view name) const;
  // The tensor's bytes inside the map (validated to lie inside the file).
  std::span<const std::byte> tensor_data(const TensorInfo& t) const;

 private:
  Reader() = default;
  void parse(const ReadLimits& limits);

  std::string name_;
  std::unique_ptr<MappedFile> map_;
  std::span<const std::byte> bytes_;
  uint32_t version_ = 0;
  size_t alignment_ = kDefaultAlignment;
  uint64_t data_offset_ = 0;
  std::vector<std::pair<std::string, Value>> metadata_;
  std::unordered_map<std::string, size_t> metadata_index_;
  std::vector<TensorInfo> tensors_;
  std::unordered_map<std::string, size_t> tensor_index_;
};

}  // namespace navee::gguf
