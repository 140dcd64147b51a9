#pragma once
// `navee quantize` as a function, for `navee convert --type q8_0|q4_k_m|...` (which writes a float file
// first and quantizes it with exactly the rules of navee quantize).

#include <string>

namespace navee::cli {

// Re-encodes INPUT into OUTPUT with TYPE (any name `navee quantize` takes); throws navee::Error.
void quantize_gguf_file(const std::string& input, const std::string& output, const std::string& type, int threads);
// Whether `navee quantize` knows TYPE (case-insensitive).
bool is_quantize_type(const std::string& type);

}  // namespace navee::cli
