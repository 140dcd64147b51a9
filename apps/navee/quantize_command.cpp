// `navee quantize IN.gguf OUT.gguf TYPE`: re-encode a model's weights with ggml's reference quantizers
// (no importance matrix), choosing per-tensor types the way llama.cpp's llama-quantize does, so that a
// file made here equals one made by llama-quantize from the same f32/f16 source.
//
// Which tensors change: 2-D (or higher) tensors whose name ends in "weight", whose first dimension is a
// multiple of the target's block size, except the few llama.cpp never quantizes (MoE router, position
// and token-type embeddings). Norms, biases and anything else keep their type and bytes.
//
// Per-tensor types for a quantized TYPE (unless --pure):
// - output.weight gets Q6_K (Q8_0 stays Q8_0), as llama.cpp does for every quantized file type;
// - q4_k_m / q5_k_m: Q4_K / Q5_K everywhere, but Q6_K for attn_v.weight and ffn_down.weight in the
//   layers llama.cpp's use_more_bits picks (the first and last eighth of the layers and every third one
//   in between), counted in file order like llama.cpp.
// Tensors are written in llama.cpp's loader order (tensors outside blocks first, then block by block, each
// group by name), which is the order llama-quantize writes and counts layers in.
// Simplification against llama.cpp: a tensor whose rows do not divide into the chosen type's blocks is
// left as it is (llama.cpp falls back to another type), and the IQ and Q2_K/Q3_K mixes are not offered.

#include "cli_util.hpp"
#include "commands.hpp"
#include "quantize_file.hpp"

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace navee::cli {
namespace {

// llama.cpp's llama_ftype values written to general.file_type.
struct Target {
  std::string_view name;
  DType type;
  bool k_m_mix;        // Q6_K for the attn_v / ffn_down layers that use_more_bits selects
  uint32_t file_type;  // plain K types are labelled as llama.cpp's _S variant (one type throughout)
};

constexpr Target kTargets[] = {
    {"f32", DType::F32, false, 0},     {"f16", DType::F16, false, 1},     {"bf16", DType::BF16, false, 32},
    {"q8_0", DType::Q8_0, false, 7},   {"q4_0", DType::Q4_0, false, 2},   {"q4_1", DType::Q4_1, false, 3},
    {"q5_0", DType::Q5_0, false, 8},   {"q5_1", DType::Q5_1, false, 9},   {"q2_k", DType::Q2_K, false, 10},
    {"q3_k", DType::Q3_K, false, 11},  {"q4_k", DType::Q4_K, false, 14},  {"q5_k", DType::Q5_K, false, 16},
    {"q6_k", DType::Q6_K, false, 18},  {"q4_k_m", DType::Q4_K, true, 15}, {"q5_k_m", DType::Q5_K, true, 17},
};

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

const Target& parse_target(std::string_view name) {
  const std::string lower = lowercase(name);
  for (const Target& t : kTargets) {
    if (t.name == lower) return t;
  }
  std::string known;
  for (const Target& t : kTargets) known += fmt::format("{}{}", known.empty() ? "" : ", ", t.name);
  fail("quantize: unknown TYPE '{}', expected one of {}", name, known);
}

bool is_quantized(DType type) { return dtype_info(type).block_elems > 1; }

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool contains(std::string_view s, std::string_view part) { return s.find(part) != std::string_view::npos; }

bool is_quantizable_weight(const gguf::TensorInfo& t) {
  if (t.ne.size() < 2 || !ends_with(t.name, "weight")) return false;
  // Tensors llama.cpp keeps in full precision whatever the file type.
  for (std::string_view keep : {"ffn_gate_inp", "pos_embd", "position_embd", "token_types", "ssm_conv1d",
                                "attn_rel_b"}) {
    if (contains(t.name, keep)) return false;
  }
  return true;
}

// llama.cpp's weight_name_comparer: block index ("blk.N.", -1 outside blocks), then name.
int block_index(std::string_view name) {
  constexpr std::string_view prefix = "blk.";
  if (name.substr(0, prefix.size()) != prefix) return -1;
  int value = 0;
  size_t i = prefix.size();
  if (i >= name.size() || !std::isdigit(static_cast<unsigned char>(name[i]))) return -1;
  for (; i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])); ++i) {
    if (value > 100000000) return -1;  // no real model has that many blocks; keeps the parse in range
    value = value * 10 + (name[i] - '0');
  }
  return value;
}

std::vector<const gguf::TensorInfo*> in_llama_order(const std::vector<gguf::TensorInfo>& tensors) {
  std::vector<const gguf::TensorInfo*> order;
  for (const auto& t : tensors) order.push_back(&t);
  std::stable_sort(order.begin(), order.end(), [](const gguf::TensorInfo* a, const gguf::TensorInfo* b) {
    const int la = block_index(a->name);
    const int lb = block_index(b->name);
    if (la != lb) return la < lb;
    return a->name < b->name;
  });
  return order;
}

// llama.cpp's use_more_bits(i, n).
bool use_more_bits(int i, int n) { return i < n / 8 || i >= 7 * n / 8 || (i - n / 8) % 3 == 2; }

class TypeChooser {
 public:
  TypeChooser(const gguf::Reader& in, const Target& target, bool pure) : target_(target), pure_(pure) {
    for (const auto& t : in.tensors()) {
      if (contains(t.name, "attn_v.weight")) ++n_attn_v_;
      if (contains(t.name, "ffn_down")) ++n_ffn_down_;
    }
  }

  // Call once per tensor, in file order (the layer counters advance like llama.cpp's).
  DType choose(const gguf::TensorInfo& t) {
    if (!is_quantizable_weight(t)) return t.type;
    DType type = target_.type;
    if (!pure_ && is_quantized(target_.type)) {
      if (t.name == "output.weight") {
        if (target_.type != DType::Q8_0) type = DType::Q6_K;
      } else if (contains(t.name, "attn_v.weight")) {
        if (target_.k_m_mix && use_more_bits(i_attn_v_, n_attn_v_)) type = DType::Q6_K;
        ++i_attn_v_;
      } else if (contains(t.name, "ffn_down")) {
        if (target_.k_m_mix && use_more_bits(i_ffn_down_, n_ffn_down_)) type = DType::Q6_K;
        ++i_ffn_down_;
      }
    }
    if (t.ne[0] % dtype_info(type).block_elems != 0) return t.type;  // see the file comment
    return type;
  }

 private:
  const Target& target_;
  bool pure_;
  int n_attn_v_ = 0;
  int n_ffn_down_ = 0;
  int i_attn_v_ = 0;
  int i_ffn_down_ = 0;
};

std::vector<std::byte> convert_tensor(const gguf::Reader& in, const gguf::TensorInfo& t, DType to,
                                      ThreadPool& pool) {
  const auto src = in.tensor_data(t);
  if (to == t.type) return std::vector<std::byte>(src.begin(), src.end());
  const DTypeInfo& from_info = dtype_info(t.type);
  if (!from_info.weight_supported) {
    fail("{}: tensor '{}' has type {}, which navee cannot read to re-quantize", in.display_name(), t.name,
         from_info.name);
  }
  const int64_t n_per_row = t.ne[0];
  const size_t src_row = dtype_row_bytes(t.type, n_per_row);
  const size_t dst_row = dtype_row_bytes(to, n_per_row);
  std::vector<std::byte> out(dst_row * static_cast<size_t>(t.rows()));
  pool.parallel_for(t.rows(), 16, [&](int64_t begin, int64_t end) {
    std::vector<float> row(static_cast<size_t>(n_per_row));
    for (int64_t r = begin; r < end; ++r) {
      dequantize_row(t.type, src.data() + static_cast<size_t>(r) * src_row, row.data(), n_per_row);
      if (!quantize_row(to, row.data(), out.data() + static_cast<size_t>(r) * dst_row, n_per_row))
        fail("quantize: no quantizer for {}", dtype_name(to));
    }
  });
  return out;
}

struct QuantizeOptions {
  std::string input;
  std::string output;
  std::string type;
  bool pure = false;
  int threads = 0;
};

void run_quantize(const QuantizeOptions& options) {
  const Target& target = parse_target(options.type);
  const auto in = gguf::Reader::open(options.input);

  gguf::Writer out;
  for (const auto& [key, value] : in->metadata()) out.set(key, value);
  out.set_u32("general.quantization_version", 2);
  out.set_u32("general.file_type", target.file_type);

  ThreadPool pool(options.threads);
  TypeChooser chooser(*in, target, options.pure);
  const auto tensors = in_llama_order(in->tensors());
  uint64_t bytes_in = 0;
  uint64_t bytes_out = 0;
  for (size_t i = 0; i < tensors.size(); ++i) {
    const gguf::TensorInfo& t = *tensors[i];
    const DType to = chooser.choose(t);
    auto data = convert_tensor(*in, t, to, pool);
    std::fprintf(stderr, "[%3zu/%3zu] %-32s %-14s %5s -> %-5s %10s -> %s\n", i + 1, tensors.size(), t.name.c_str(),
                 t.shape_string().c_str(), std::string(dtype_info(t.type).name).c_str(),
                 std::string(dtype_name(to)).c_str(), human_bytes(t.nbytes).c_str(), human_bytes(data.size()).c_str());
    bytes_in += t.nbytes;
    bytes_out += data.size();
    out.add_tensor(t.name, t.ne, to, data);
  }
  out.write(options.output);
  std::fprintf(stderr, "wrote %s (%s): tensor data %s -> %s\n", options.output.c_str(),
               std::string(target.name).c_str(), human_bytes(bytes_in).c_str(), human_bytes(bytes_out).c_str());
}

}  // namespace

void quantize_gguf_file(const std::string& input, const std::string& output, const std::string& type, int threads) {
  QuantizeOptions o;
  o.input = input;
  o.output = output;
  o.type = type;
  o.threads = threads;
  run_quantize(o);
}

bool is_quantize_type(const std::string& type) {
  const std::string lower = lowercase(type);
  for (const Target& t : kTargets) {
    if (t.name == lower) return true;
  }
  return false;
}

void register_quantize(CLI::App& app) {
  auto options = std::make_shared<QuantizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "quantize", "Re-encode a GGUF model's weights (ggml reference quantizers, llama.cpp's per-tensor types)");
  cmd->add_option("input", options->input, "GGUF model to read")->required();
  cmd->add_option("output", options->output, "GGUF file to write (replaced atomically)")->required();
  cmd->add_option("type", options->type,
                  "f32 f16 bf16 q8_0 q4_0 q4_1 q5_0 q5_1 q2_k q3_k q4_k q5_k q6_k q4_k_m q5_k_m")
      ->required();
  cmd->add_flag("--pure", options->pure, "Give every quantizable weight TYPE (no Q6_K output/attn_v/ffn_down)");
  cmd->add_option("--threads,-j", options->threads, "Worker threads (default: all cores)");
  cmd->callback([options] { run_quantize(*options); });
}

}  // namespace navee::cli
