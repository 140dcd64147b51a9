// `navee convert HF_DIR --out M.gguf [--mmproj-out P.gguf] [--type TYPE]`: a Hugging Face DeepSeek-VL2
// folder (config.json, model.safetensors or shards + index, tokenizer.json) into the text GGUF and the
// mmproj GGUF of docs/deepseek-vl2.md.
//
// --type f32|f16|bf16 writes the text file directly. A quantized type (q8_0, q4_k_m, ... any type of
// navee quantize) writes a BF16 file next to --out first (lossless: the checkpoints are BF16) and
// quantizes it into --out with navee quantize's per-tensor rules, then removes it. The mmproj file gets
// --type when it is a float type, else F16 (--mmproj-type overrides).

#include "cli_util.hpp"
#include "commands.hpp"
#include "quantize_file.hpp"

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/hf/convert.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace navee::cli {
namespace {

struct ConvertArgs {
  std::string hf_dir;
  std::string out;
  std::string mmproj_out;
  std::string type = "bf16";
  std::string mmproj_type;
  int threads = 0;
};

std::optional<DType> float_type(const std::string& name) {
  const auto t = dtype_from_name(name);
  if (t && (*t == DType::F32 || *t == DType::F16 || *t == DType::BF16)) return t;
  return std::nullopt;
}

// Removes the intermediate file however the conversion ends.
struct RemoveOnExit {
  std::filesystem::path path;
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

void run_convert(const ConvertArgs& a) {
  const auto text_float = float_type(a.type);
  if (!text_float && !is_quantize_type(a.type))
    fail("convert: --type '{}' is neither f32, f16, bf16 nor a type of navee quantize (q8_0, q4_k_m, ...)", a.type);
  hf::ConvertOptions o;
  o.hf_dir = a.hf_dir;
  o.mmproj_out = a.mmproj_out;
  o.text_type = text_float.value_or(DType::BF16);
  o.mmproj_type = text_float.value_or(DType::F16);
  if (!a.mmproj_type.empty()) {
    const auto t = float_type(a.mmproj_type);
    if (!t) fail("convert: --mmproj-type '{}' is not f32, f16 or bf16", a.mmproj_type);
    o.mmproj_type = *t;
  }
  std::unique_ptr<RemoveOnExit> intermediate;
  if (text_float) {
    o.text_out = a.out;
  } else {
    o.text_out = a.out + ".bf16-tmp.gguf";
    intermediate = std::make_unique<RemoveOnExit>();
    intermediate->path = o.text_out;
  }
  const hf::ConvertSummary s = hf::convert_deepseek_vl2(o);
  if (!text_float) quantize_gguf_file(o.text_out.string(), a.out, a.type, a.threads);
  fmt::print("{}: {} language model, {} tensors ({} {}) -> {}\n", a.hf_dir, s.arch, s.text_tensors,
             human_bytes(s.text_bytes), dtype_name(o.text_type), a.out);
  if (!a.mmproj_out.empty())
    fmt::print("{}: vision tower + projector, {} tensors ({} {}) -> {}\n", a.hf_dir, s.mmproj_tensors,
               human_bytes(s.mmproj_bytes), dtype_name(o.mmproj_type), a.mmproj_out);
}

}  // namespace

void register_convert(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Hugging Face DeepSeek-VL2 folder -> text GGUF (llama.cpp deepseek/deepseek2) + mmproj GGUF");
  cmd->add_option("hf_dir", a->hf_dir, "Folder with config.json, tokenizer.json, model.safetensors (or shards + index)")
      ->required();
  cmd->add_option("--out,-o", a->out, "Text GGUF to write (replaced atomically)")->required();
  cmd->add_option("--mmproj-out", a->mmproj_out, "mmproj GGUF to write: SigLIP tower, projector, layout vectors");
  cmd->add_option("--type", a->type, "f32 f16 bf16, or a navee quantize type (q8_0 q4_k_m ...)")->capture_default_str();
  cmd->add_option("--mmproj-type", a->mmproj_type, "f32 f16 bf16 (default: --type when it is one of these, else f16)");
  cmd->add_option("--threads,-j", a->threads, "Worker threads for quantizing (default: all cores)");
  cmd->callback([a] { run_convert(*a); });
}

}  // namespace navee::cli
