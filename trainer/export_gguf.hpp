#pragma once
// The trained model as the two files a LLaVA-1.5 download has: the text model GGUF (llama.cpp's llama
// names and keys, the demo SentencePiece vocabulary) and the mmproj GGUF (the legacy LLaVA converter's CLIP
// names and keys), written with navee's GGUF writer so they load exactly as downloaded files do.

#include "tiny_vlm.hpp"

#include <navee/core/dtype.hpp>
#include <navee/model/tokenizer.hpp>

#include <filesystem>
#include <string>

namespace navee::trainer {

struct ExportInfo {
  std::string name = "navee-drive-vlm";
  std::string description;  // general.description: how it was trained
};

// 2-D weights in `type` (F32, F16 or Q8_0; a matrix whose rows do not divide into the type's blocks stays
// F16), norms, biases and the class embedding in F32. Atomic writes; returns the file size.
uint64_t write_text_gguf(const std::filesystem::path& path, TinyVlm& model, DType type, const ExportInfo& info);
uint64_t write_mmproj_gguf(const std::filesystem::path& path, TinyVlm& model, DType type, const ExportInfo& info);

// The inverse: a model's parameters from a text + mmproj pair written by the functions above (weights
// dequantized to f32), to fine-tune the shipped files or to run libtorch on exactly their weights. Throws
// naming the file and tensor when a tensor is missing or its shape differs from the model's.
void load_gguf_weights(TinyVlm& model, const std::filesystem::path& text, const std::filesystem::path& mmproj);
// The shape stored in a text + mmproj pair (n_vocab, widths, block counts, heads).
TinyVlmShape shape_of_gguf(const std::filesystem::path& text, const std::filesystem::path& mmproj);

// The demo vocabulary as navee's Tokenizer (through a vocabulary-only GGUF written into `scratch_dir`, so
// that the trainer tokenizes with the very code that reads the exported file).
Tokenizer demo_tokenizer(const std::filesystem::path& scratch_dir);

}  // namespace navee::trainer
