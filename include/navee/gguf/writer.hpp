#pragma once
// GGUF writer (version 3): used by tests, tools, the bench model generator and `navee quantize`.

#include <navee/core/dtype.hpp>
#include <navee/gguf/value.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace navee::gguf {

class Writer {
 public:
  // Metadata keeps insertion order; setting a key again replaces its value in place.
  void set(std::string key, Value value);
  void set_u32(std::string key, uint32_t v) { set(std::move(key), Value{v}); }
  void set_i32(std::string key, int32_t v) { set(std::move(key), Value{v}); }
  void set_f32(std::string key, float v) { set(std::move(key), Value{v}); }
  void set_bool(std::string key, bool v) { set(std::move(key), Value{v}); }
  void set_string(std::string key, std::string v) { set(std::move(key), Value{std::move(v)}); }

  // ne in ggml order. `data` must hold dtype_row_bytes(type, ne[0]) * rows bytes; it is copied.
  void add_tensor(std::string name, std::vector<int64_t> ne, DType type, std::span<const std::byte> data);

  // A tensor whose bytes are produced while writing: `fill` receives the tensor's whole data
  // (dtype_row_bytes(type, ne[0]) * rows bytes, zeroed) once per write()/to_bytes(), so a multi-gigabyte
  // model is never held in memory, only its largest tensor. Called in insertion order on the writing
  // thread; an exception from it aborts the write (write() then leaves no file).
  using TensorFill = std::function<void(std::span<std::byte> dst)>;
  void add_tensor_source(std::string name, std::vector<int64_t> ne, DType type, TensorFill fill);

  // Writes to `path` atomically (temporary file + rename), so a failure never leaves a partial file.
  // Alignment comes from general.alignment when set, else 32.
  void write(const std::filesystem::path& path) const;
  std::vector<std::byte> to_bytes() const;

 private:
  struct Tensor {
    std::string name;
    std::vector<int64_t> ne;
    DType type;
    size_t nbytes = 0;
    std::vector<std::byte> data;  // used when `fill` is empty
    TensorFill fill;
  };
  // Validates name, shape and type; returns the data size the tensor must have.
  size_t checked_tensor_bytes(const std::string& name, const std::vector<int64_t>& ne, DType type) const;
  std::vector<std::pair<std::string, Value>> metadata_;
  std::vector<Tensor> tensors_;
};

}  // namespace navee::gguf
