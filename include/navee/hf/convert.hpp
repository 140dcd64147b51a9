#pragma once
// Hugging Face DeepSeek-VL2 folder -> GGUF: the language model in llama.cpp's `deepseek` (MHA) or
// `deepseek2` (MLA) architecture with its BPE vocabulary, and the vision tower + projector + layout vectors
// as an mmproj file (clip.projector_type "deepseek-vl2"). The layout, every key and tensor, is in
// docs/deepseek-vl2.md ("GGUF layout"); this is its only writer.

#include <navee/core/dtype.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace navee::hf {

struct ConvertOptions {
  std::filesystem::path hf_dir;
  std::filesystem::path text_out;    // required
  std::filesystem::path mmproj_out;  // empty: no mmproj
  // Type of the text file's matrices: F32, F16 or BF16 (quantized files are made from a float one by the
  // quantizer of `navee quantize`). 1-D tensors and the MoE router are F32 whatever this says.
  DType text_type = DType::BF16;
  DType mmproj_type = DType::F16;  // F32, F16 or BF16
};

struct ConvertSummary {
  std::string arch;  // "deepseek" or "deepseek2"
  size_t text_tensors = 0;
  size_t mmproj_tensors = 0;
  uint64_t text_bytes = 0;    // tensor data written
  uint64_t mmproj_bytes = 0;
};

// Reads config.json, processor_config.json, tokenizer.json (+ tokenizer_config.json) and the safetensors
// weights (single or sharded), checks every tensor's name and shape against the config, and writes the
// files atomically. Throws navee::Error naming the file, field or tensor at fault (a checkpoint tensor that
// the layout has no place for is an error too: it would mean a different model).
ConvertSummary convert_deepseek_vl2(const ConvertOptions& options);

// llama.cpp's general.file_type for a whole-file type (0 f32, 1 f16, 32 bf16, ...).
uint32_t llama_file_type(DType type);

}  // namespace navee::hf
