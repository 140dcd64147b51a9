#pragma once
// Weight views into a GGUF map, shared by the model loaders (llama, CLIP): every tensor is found by
// name, its shape and type are checked, and errors name the file, the tensor and what was expected.

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/kernels/matmul.hpp>
#include <navee/model/llama_model.hpp>

#include <fmt/format.h>

#include <cstdint>
#include <initializer_list>
#include <string>

namespace navee::weights {

inline std::string shape_str(std::initializer_list<int64_t> ne) {
  std::string s = "[";
  for (int64_t v : ne) s += fmt::format("{}{}", s.size() > 1 ? ", " : "", v);
  return s + "]";
}

// The tensor `name` with exactly the shape `ne` (ggml order).
inline const gguf::TensorInfo& find_checked(const gguf::Reader& f, const std::string& name,
                                            std::initializer_list<int64_t> ne) {
  const gguf::TensorInfo* t = f.find_tensor(name);
  if (t == nullptr) fail("{}: tensor '{}' is missing (expected shape {})", f.display_name(), name, shape_str(ne));
  bool same = t->ne.size() == ne.size();
  if (same) {
    size_t i = 0;
    for (int64_t v : ne) same = same && t->ne[i++] == v;
  }
  if (!same)
    fail("{}: tensor '{}' has shape {}, expected {}", f.display_name(), name, t->shape_string(), shape_str(ne));
  return *t;
}

// A [rows x cols] view; the type must be one navee multiplies, and cols a whole number of its blocks.
inline WeightMatrix as_matrix(const gguf::Reader& f, const gguf::TensorInfo& t, int64_t cols, int64_t rows) {
  if (!dtype_info(t.type).weight_supported)
    fail("{}: tensor '{}' has weight type {}, which navee cannot multiply (supported: F32 F16 BF16 Q8_0 Q4_0 "
         "Q4_1 Q5_0 Q5_1 Q2_K Q3_K Q4_K Q5_K Q6_K)",
         f.display_name(), t.name, dtype_name(t.type));
  if (cols % dtype_info(t.type).block_elems != 0)
    fail("{}: tensor '{}' of type {} has rows of {} values, not a multiple of its block size {}", f.display_name(),
         t.name, dtype_name(t.type), cols, dtype_info(t.type).block_elems);
  WeightMatrix w;
  w.type = t.type;
  w.data = f.tensor_data(t).data();
  w.rows = rows;
  w.cols = cols;
  return w;
}

inline WeightMatrix matrix(const gguf::Reader& f, const std::string& name, int64_t cols, int64_t rows) {
  return as_matrix(f, find_checked(f, name, {cols, rows}), cols, rows);
}

// A 1-D f32 weight (norm scales, biases): a view into the map when stored as aligned F32, converted once
// from F16/BF16 otherwise.
inline NormWeight vector(const gguf::Reader& f, const std::string& name, int64_t n) {
  const auto& t = find_checked(f, name, {n});
  if (t.type != DType::F32 && t.type != DType::F16 && t.type != DType::BF16)
    fail("{}: tensor '{}' has type {}, expected f32 (or f16/bf16)", f.display_name(), name, dtype_name(t.type));
  NormWeight w;
  w.n = n;
  const auto bytes = f.tensor_data(t);
  // Views need 4-byte alignment; GGUF data offsets are aligned to general.alignment (>= 1), so check.
  if (t.type == DType::F32 && reinterpret_cast<uintptr_t>(bytes.data()) % alignof(float) == 0) {
    w.data = reinterpret_cast<const float*>(bytes.data());
    return w;
  }
  w.converted.resize(static_cast<size_t>(n));
  dequantize_row(t.type, bytes.data(), w.converted.data(), n);
  w.data = w.converted.data();
  return w;
}

}  // namespace navee::weights
