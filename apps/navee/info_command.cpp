// `navee info MODEL.gguf [--json]`: what a GGUF file holds — format version, alignment, architecture and
// its hyper-parameters, every tensor (name, type, shape, bytes), totals per weight type, and every
// metadata key with a shortened value. Works on any GGUF, text models and mmproj (clip) files alike.

#include "cli_util.hpp"
#include "commands.hpp"

#include <navee/core/dtype.hpp>
#include <navee/gguf/reader.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace navee::cli {
namespace {

constexpr size_t kMaxValueDisplay = 100;  // bytes of a metadata value shown in the text summary
constexpr size_t kMaxArrayItems = 8;      // items of an array shown before "..."

// Hyper-parameters worth a line of their own, as suffixes of "<arch>." (and of "clip.vision." for
// mmproj files, whose architecture is "clip").
constexpr std::string_view kHyperParameterSuffixes[] = {
    "block_count",
    "embedding_length",
    "feed_forward_length",
    "attention.head_count",
    "attention.head_count_kv",
    "context_length",
    "rope.dimension_count",
    "rope.freq_base",
    "attention.layer_norm_rms_epsilon",
    "attention.layer_norm_epsilon",
    "vocab_size",
    "image_size",
    "patch_size",
    "projection_dim",
    // DeepSeekMoE and MLA (deepseek, deepseek2), as navee convert writes them (docs/deepseek-vl2.md)
    "leading_dense_block_count",
    "expert_count",
    "expert_used_count",
    "expert_shared_count",
    "expert_feed_forward_length",
    "expert_weights_scale",
    "expert_weights_norm",
    "expert_gating_func",
    "attention.q_lora_rank",
    "attention.kv_lora_rank",
    "attention.key_length_mla",
    "attention.value_length_mla",
    // mmproj files: the projector and DeepSeek-VL2's tiling
    "projector_type",
    "deepseek_vl2.candidate_resolutions",
    "deepseek_vl2.downsample_ratio",
};

// Tokenizer and prompt keys shown beside the hyper-parameters.
constexpr std::string_view kModelKeys[] = {"tokenizer.ggml.model", "tokenizer.ggml.pre", "navee.prompt_template"};

struct HyperParameter {
  std::string key;
  const gguf::Value* value;
};

struct TypeTotal {
  size_t tensors = 0;
  int64_t elements = 0;
  uint64_t bytes = 0;
};

struct InfoOptions {
  std::string path;
  bool json = false;
};

std::vector<HyperParameter> hyper_parameters(const gguf::Reader& file, const std::string& arch) {
  std::vector<std::string> prefixes = {arch + "."};
  if (arch == "clip") prefixes.push_back("clip.vision.");
  std::vector<HyperParameter> found;
  for (const auto suffix : kHyperParameterSuffixes) {
    for (const auto& prefix : prefixes) {
      const std::string key = prefix + std::string(suffix);
      if (const gguf::Value* v = file.find(key)) found.push_back({key, v});
    }
  }
  return found;
}

// The vocabulary size the way llama.cpp gets it when the architecture does not state it.
std::optional<size_t> tokenizer_vocab_size(const gguf::Reader& file) {
  const gguf::Value* v = file.find("tokenizer.ggml.tokens");
  if (v == nullptr || v->as_array() == nullptr) return std::nullopt;
  return v->as_array()->items.size();
}

std::map<uint32_t, TypeTotal> totals_by_type(const gguf::Reader& file) {
  std::map<uint32_t, TypeTotal> totals;  // keyed by ggml type id: the table lists types in ggml's order
  for (const auto& t : file.tensors()) {
    auto& total = totals[static_cast<uint32_t>(t.type)];
    ++total.tensors;
    total.elements += t.n_elements();
    total.bytes += t.nbytes;
  }
  return totals;
}

std::string display_value(const gguf::Value& v) {
  return escape_for_terminal(truncate_for_display(v.to_display(kMaxArrayItems), kMaxValueDisplay));
}

std::string type_of(const gguf::Value& v) {
  if (const gguf::Array* a = v.as_array()) return fmt::format("{}[{}]", gguf::value_type_name(a->element_type), a->items.size());
  return std::string(gguf::value_type_name(v.type()));
}

void print_text(const gguf::Reader& file) {
  const std::string arch = file.get_string("general.architecture").value_or("");
  fmt::print("file:          {}\n", file.display_name());
  fmt::print("size:          {} ({} bytes)\n", human_bytes(file.file_size()), file.file_size());
  fmt::print("gguf version:  {}\n", file.version());
  fmt::print("alignment:     {}\n", file.alignment());
  fmt::print("data offset:   {}\n", file.data_offset());
  fmt::print("architecture:  {}\n", arch.empty() ? "(general.architecture not set)" : arch);
  if (const auto name = file.get_string("general.name")) fmt::print("name:          {}\n", escape_for_terminal(*name));

  const auto hparams = hyper_parameters(file, arch);
  const auto vocab = tokenizer_vocab_size(file);
  if (!hparams.empty() || vocab) {
    fmt::print("\nhyper-parameters:\n");
    for (const auto& h : hparams) fmt::print("  {:<44} {}\n", h.key, display_value(*h.value));
    if (vocab) fmt::print("  {:<44} {}\n", "vocab size (tokenizer.ggml.tokens)", *vocab);
    for (const auto key : kModelKeys) {
      if (const gguf::Value* v = file.find(key)) fmt::print("  {:<44} {}\n", key, display_value(*v));
    }
  }

  const auto& tensors = file.tensors();
  size_t name_width = 4;
  for (const auto& t : tensors) name_width = std::max(name_width, t.name.size());
  fmt::print("\ntensors: {}\n", tensors.size());
  if (!tensors.empty()) {
    fmt::print("  {:<{}}  {:<6}  {:<24}  {:>12}\n", "name", name_width, "type", "shape", "bytes");
    for (const auto& t : tensors) {
      fmt::print("  {:<{}}  {:<6}  {:<24}  {:>12}\n", escape_for_terminal(t.name), name_width, dtype_name(t.type),
                 t.shape_string(), t.nbytes);
    }
  }

  const auto totals = totals_by_type(file);
  uint64_t all_bytes = 0;
  for (const auto& [id, total] : totals) all_bytes += total.bytes;
  if (!totals.empty()) {
    fmt::print("\nper-type totals:\n");
    fmt::print("  {:<6}  {:>7}  {:>14}  {:>14}  {:>10}  {:>6}\n", "type", "tensors", "elements", "bytes", "", "share");
    for (const auto& [id, total] : totals) {
      const double share = all_bytes == 0 ? 0.0 : 100.0 * static_cast<double>(total.bytes) / static_cast<double>(all_bytes);
      fmt::print("  {:<6}  {:>7}  {:>14}  {:>14}  {:>10}  {:>5.1f}%\n", dtype_name(static_cast<DType>(id)),
                 total.tensors, total.elements, total.bytes, human_bytes(total.bytes), share);
    }
    fmt::print("  {:<6}  {:>7}  {:>14}  {:>14}  {:>10}\n", "all", tensors.size(), "", all_bytes, human_bytes(all_bytes));
  }

  const auto& metadata = file.metadata();
  size_t key_width = 3;
  for (const auto& [key, value] : metadata) key_width = std::max(key_width, key.size());
  fmt::print("\nmetadata: {} keys\n", metadata.size());
  for (const auto& [key, value] : metadata) {
    fmt::print("  {:<{}}  {:<14}  {}\n", escape_for_terminal(key), key_width, type_of(value), display_value(value));
  }
}

// Scalars as JSON values; arrays summarised (element type, length, the first few items).
nlohmann::json value_json(const gguf::Value& v) {
  if (const gguf::Array* a = v.as_array()) {
    nlohmann::json head = nlohmann::json::array();
    for (size_t i = 0; i < std::min(a->items.size(), kMaxArrayItems); ++i) head.push_back(value_json(a->items[i]));
    return {{"element_type", gguf::value_type_name(a->element_type)}, {"count", a->items.size()}, {"head", head}};
  }
  if (const std::string* s = v.as_string()) return *s;
  if (const auto b = v.as_bool()) return *b;
  if (v.is_float()) return *v.as_float();
  if (const auto i = v.as_int()) return *i;
  return v.to_display();  // uint64 above INT64_MAX
}

void print_json(const gguf::Reader& file) {
  const std::string arch = file.get_string("general.architecture").value_or("");
  nlohmann::json out;
  out["file"] = file.display_name();
  out["file_size"] = file.file_size();
  out["version"] = file.version();
  out["alignment"] = file.alignment();
  out["data_offset"] = file.data_offset();
  out["architecture"] = arch;
  nlohmann::json hparams = nlohmann::json::object();
  for (const auto& h : hyper_parameters(file, arch)) hparams[h.key] = value_json(*h.value);
  out["hyper_parameters"] = hparams;
  if (const auto vocab = tokenizer_vocab_size(file)) out["vocab_size"] = *vocab;

  nlohmann::json tensors = nlohmann::json::array();
  for (const auto& t : file.tensors()) {
    tensors.push_back({{"name", t.name},
                       {"type", dtype_name(t.type)},
                       {"shape", t.ne},
                       {"offset", t.offset},
                       {"bytes", t.nbytes}});
  }
  out["tensors"] = tensors;
  nlohmann::json totals = nlohmann::json::object();
  for (const auto& [id, total] : totals_by_type(file)) {
    totals[std::string(dtype_name(static_cast<DType>(id)))] = {
        {"tensors", total.tensors}, {"elements", total.elements}, {"bytes", total.bytes}};
  }
  out["type_totals"] = totals;
  nlohmann::json metadata = nlohmann::json::array();
  for (const auto& [key, value] : file.metadata()) {
    metadata.push_back({{"key", key}, {"type", type_of(value)}, {"value", value_json(value)}});
  }
  out["metadata"] = metadata;
  // A file's strings need not be valid UTF-8; JSON must be: invalid bytes become U+FFFD.
  fmt::print("{}\n", out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace));
}

void run_info(const InfoOptions& options) {
  const auto file = gguf::Reader::open(options.path);
  if (options.json) {
    print_json(*file);
  } else {
    print_text(*file);
  }
}

}  // namespace

void register_info(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Describe a GGUF file: hyper-parameters, tensors, metadata");
  cmd->add_option("model", options->path, "GGUF file (text model or mmproj)")->required();
  cmd->add_flag("--json", options->json, "Print the description as JSON");
  cmd->callback([options] { run_info(*options); });
}

}  // namespace navee::cli
