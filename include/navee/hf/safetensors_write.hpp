#pragma once
// Writing a safetensors file (the layout safetensors.hpp reads) tensor by tensor: each tensor's values are
// produced when its turn comes, so a checkpoint of many GB never has to be in memory at once.

#include <navee/hf/safetensors.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace navee::hf {

struct StTensorToWrite {
  std::string name;
  std::vector<int64_t> shape;  // row-major (PyTorch order)
  // Fills all the tensor's elements (as float; stored as BF16, rounded to nearest even).
  std::function<void(std::span<float>)> fill;
};

// Writes `tensors` in the given order as BF16 (header padded to 8 bytes, as the reference writer does),
// atomically (a temporary file renamed into place). Throws navee::Error naming the file or tensor.
void write_safetensors_bf16(const std::filesystem::path& path, const std::vector<StTensorToWrite>& tensors);

}  // namespace navee::hf
