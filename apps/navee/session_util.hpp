#pragma once
// Opening a decoder session for a command's --exit-layer: the session runs (and caches) only as deep as
// the exit, so deeper blocks are never read.

#include <navee/kernels/gemm.hpp>
#include <navee/model/decoder_session.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace navee::cli {

// exit_layer 0 means all blocks; anything outside 0 .. n_layer is refused naming the model file.
DecoderSession open_exit_session(std::shared_ptr<const LlamaModel> model, const std::string& model_path,
                                 int exit_layer, int64_t n_ctx, int threads, Numerics numerics = Numerics::Exact);

// The --numerics values: "exact" (default) and "llama.cpp" (round inside attention as llama.cpp's CPU
// backend does; docs/numerics.md). Anything else is refused, listing both.
inline constexpr const char* kNumericsHelp =
    "exact (default) | llama.cpp: round inside attention as llama.cpp's CPU backend does (slower; docs/numerics.md)";
Numerics parse_numerics(const std::string& name);

// The --vision-precision values: "exact" (default) and "bf16" (the vision encoder's F16 products as bf16
// pairs where the CPU has AVX-512 BF16: about twice as fast, off by bf16 rounding; include/navee/kernels/gemm.hpp).
inline constexpr const char* kVisionPrecisionHelp =
    "exact (default) | bf16: the vision encoder's products in bf16 where the CPU has AVX-512 BF16 (about 2x "
    "faster, bf16 rounding; docs/numerics.md)";
GemmPrecision parse_vision_precision(const std::string& name);

}  // namespace navee::cli
