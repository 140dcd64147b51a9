#pragma once
// Hugging Face safetensors: one file (`model.safetensors`) or a sharded folder (`model.safetensors.index.json`
// naming a shard per tensor), memory-mapped and validated before any tensor is used.
//
// File layout: u64 little-endian header length N, N bytes of JSON
// `{"NAME": {"dtype": "BF16", "shape": [..], "data_offsets": [begin, end]}, ..., "__metadata__": {..}}`,
// then the data buffer, offsets relative to its start. Validated as the reference implementation does:
// header length within the file and at most 100 MB, a UTF-8 JSON object (fields other than dtype, shape,
// data_offsets are ignored), shapes of non-negative integers whose byte size equals end - begin, tensors
// contiguous and covering the whole buffer in offset order, no name twice. Only BF16, F16 and F32 tensors are accepted (the dtypes of the
// checkpoints navee converts); others are refused naming the tensor and its dtype.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace navee {
class MappedFile;
}

namespace navee::hf {

enum class StDType { BF16, F16, F32 };
std::string_view st_dtype_name(StDType t);  // "BF16", "F16", "F32" (safetensors' spelling)
size_t st_dtype_bytes(StDType t);

struct StTensor {
  std::string name;
  StDType dtype = StDType::F32;
  std::vector<int64_t> shape;        // row-major (PyTorch order): shape.back() is contiguous
  std::span<const std::byte> data;   // inside the map, validated
  const std::string* file = nullptr; // display name of the file holding it (for errors)

  int64_t n_elements() const;
  std::string shape_string() const;  // "[768, 128]"
  // All elements as float (BF16/F16 widened exactly). dst must hold n_elements() values.
  void to_f32(std::span<float> dst) const;
  std::vector<float> to_f32() const;
};

class SafetensorsFile {
 public:
  static constexpr uint64_t kMaxHeaderBytes = 100'000'000;  // the reference implementation's limit

  // Maps and validates `path`. Throws navee::Error naming the file and the tensor or field at fault.
  static std::shared_ptr<const SafetensorsFile> open(const std::filesystem::path& path);
  // Validates an in-memory image (fuzzing, tests). The bytes must outlive the object.
  static std::shared_ptr<const SafetensorsFile> from_bytes(std::span<const std::byte> bytes, std::string display_name);

  ~SafetensorsFile();
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const std::string& display_name() const { return name_; }
  const std::vector<StTensor>& tensors() const { return tensors_; }  // in header (name) order
  const StTensor* find(std::string_view name) const;
  const std::map<std::string, std::string>& metadata() const { return metadata_; }  // "__metadata__"

 private:
  SafetensorsFile() = default;
  void parse();

  std::string name_;
  std::unique_ptr<MappedFile> map_;
  std::span<const std::byte> bytes_;
  std::vector<StTensor> tensors_;
  std::unordered_map<std::string, size_t> index_;
  std::map<std::string, std::string> metadata_;
};

// A model's weights: a Hugging Face folder with `model.safetensors.index.json` (its weight_map names a
// shard file of the folder for every tensor) or a single `model.safetensors`.
class SafetensorsModel {
 public:
  // Throws navee::Error naming the folder, the index field, the shard or the tensor at fault: a shard name
  // that is not a plain file name of the folder, a missing shard, a tensor the index places in a shard
  // that does not hold it, a tensor held by a shard the index does not name for it.
  static SafetensorsModel open(const std::filesystem::path& dir);

  const std::vector<const StTensor*>& tensors() const { return tensors_; }  // sorted by name
  const StTensor* find(std::string_view name) const;
  const StTensor& require(std::string_view name) const;  // throws naming the folder and the tensor
  const std::vector<std::shared_ptr<const SafetensorsFile>>& files() const { return files_; }
  const std::filesystem::path& dir() const { return dir_; }
  bool sharded() const { return sharded_; }

 private:
  std::filesystem::path dir_;
  bool sharded_ = false;
  std::vector<std::shared_ptr<const SafetensorsFile>> files_;
  std::vector<const StTensor*> tensors_;
  std::unordered_map<std::string, const StTensor*> index_;
};

}  // namespace navee::hf
