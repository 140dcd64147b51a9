// tokenizer.json (+ tokenizer_config.json, special_tokens_map.json) -> the GGUF form of a byte-level BPE
// vocabulary, the way llama.cpp's converter lays it out (ids in order, added tokens typed by `special`,
// holes padded with [PADn]), plus the exact pre-tokenizer steps.

#include <navee/hf/tokenizer_json.hpp>

#include "hf/json_fields.hpp"

#include <navee/gguf/writer.hpp>

#include <fmt/format.h>

#include <map>

namespace navee::hf {
namespace {

using detail::json;
using detail::JsonObject;

constexpr int32_t kNormal = 1, kControl = 3, kUserDefined = 4, kUnused = 5;

std::string behavior_name(const JsonObject& step) {
  const std::string b = step.string_or("behavior", "");
  if (b == "Isolated") return "isolated";
  if (b == "Removed") return "removed";
  if (b == "MergedWithPrevious") return "merged_with_previous";
  if (b == "MergedWithNext") return "merged_with_next";
  if (b == "Contiguous") return "contiguous";
  fail("{} is '{}', expected Isolated, Removed, MergedWithPrevious, MergedWithNext or Contiguous", step.path("behavior"), b);
}

// A literal pattern ({"String": "..."}) as an ICU regex: quoted character by character.
std::string quote_literal(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (std::string_view("\\^$.|?*+()[]{}").find(c) != std::string_view::npos) out += '\\';
    out += c;
  }
  return out;
}

void add_steps(const JsonObject& step, std::vector<std::string>& steps) {
  const std::string type = step.string_or("type", "");
  if (type == "Sequence") {
    const json* list = step.find("pretokenizers");
    if (list == nullptr || !list->is_array()) fail("{} is missing or not a list", step.path("pretokenizers"));
    for (size_t i = 0; i < list->size(); ++i) {
      if (!(*list)[i].is_object()) fail("{}[{}] is not an object", step.path("pretokenizers"), i);
      add_steps(JsonObject{&(*list)[i], fmt::format("{}[{}]", step.path("pretokenizers"), i)}, steps);
    }
  } else if (type == "Split") {
    const JsonObject pattern = step.object("pattern");
    std::string regex;
    if (pattern.find("Regex") != nullptr) {
      regex = pattern.string_or("Regex", "");
    } else if (pattern.find("String") != nullptr) {
      regex = quote_literal(pattern.string_or("String", ""));
    } else {
      fail("{} has neither 'Regex' nor 'String'", pattern.where);
    }
    if (regex.empty()) fail("{} is an empty pattern", pattern.where);
    steps.push_back(fmt::format("split {} {} {}", behavior_name(step), step.bool_or("invert", false) ? 1 : 0, regex));
  } else if (type == "Digits") {
    steps.push_back(fmt::format("digits {}", step.bool_or("individual_digits", false) ? 1 : 0));
  } else if (type == "ByteLevel") {
    steps.push_back(fmt::format("byte_level {} {}", step.bool_or("add_prefix_space", true) ? 1 : 0,
                                step.bool_or("use_regex", true) ? 1 : 0));
  } else {
    fail("{} is '{}': only Sequence, Split, Digits and ByteLevel pre-tokenizers are supported (byte-level BPE)",
         step.path("type"), type);
  }
}

bool starts_with(const std::string& s, std::string_view p) { return s.compare(0, p.size(), p) == 0; }

// llama.cpp's name for a pre-tokenizer it hard-codes, recognised by its distinctive first splits.
std::string llama_pre_name(const std::vector<std::string>& steps) {
  const auto regex_of = [&](size_t i) -> std::string {
    if (i >= steps.size() || !starts_with(steps[i], "split ")) return "";
    const size_t sp = steps[i].find(' ', steps[i].find(' ', 6) + 1);
    return steps[i].substr(sp + 1);
  };
  if (regex_of(0) == "[\r\n]" && starts_with(regex_of(1), "\\s?[A-Za-z\xC2\xB5\xC3\x80-\xC3\x96")) return "deepseek-llm";
  if (regex_of(0) == "\\p{N}{1,3}" && starts_with(regex_of(1), "[\xE4\xB8\x80-\xE9\xBE\xA5")) return "deepseek-v3";
  if (starts_with(regex_of(0), "(?i:'s|'t|'re|'ve|'m|'ll|'d)|[^\\r\\n\\p{L}\\p{N}]?\\p{L}+|\\p{N}{1,3}")) return "llama-bpe";
  if (steps.size() == 1 && steps[0] == "byte_level 0 1") return "gpt-2";
  return "default";
}

// A token name in tokenizer_config.json / special_tokens_map.json: a string or an AddedToken object.
std::optional<std::string> token_name(const JsonObject& o, std::string_view key) {
  const json* v = o.find(key);
  if (v == nullptr) return std::nullopt;
  if (v->is_string()) return v->get<std::string>();
  if (v->is_object() && v->contains("content") && (*v)["content"].is_string()) return (*v)["content"].get<std::string>();
  fail("{} is {}, expected a token string or an object with 'content'", o.path(key), v->dump().substr(0, 60));
}

}  // namespace

BpeTokenizerData read_hf_bpe_tokenizer(const std::filesystem::path& dir, int64_t min_vocab) {
  const auto path = dir / "tokenizer.json";
  const json root = detail::read_json_file(path);
  if (!root.is_object()) fail("{}: expected a JSON object", path.string());
  const JsonObject top{&root, path.string()};
  const JsonObject model = top.object("model");
  BpeTokenizerData t;

  const std::string type = model.string_or("type", "");
  if (type != "BPE") fail("{} is '{}', expected 'BPE' (byte-level BPE)", model.path("type"), type);
  if (model.bool_or("byte_fallback", false)) fail("{} is true: SentencePiece-style byte fallback is not byte-level BPE", model.path("byte_fallback"));
  if (!model.string_or("continuing_subword_prefix", "").empty() || !model.string_or("end_of_word_suffix", "").empty())
    fail("{}: continuing_subword_prefix / end_of_word_suffix are not supported", model.where);
  if (model.find("dropout") != nullptr && model.number_or("dropout", 0.0) != 0.0)
    fail("{}: BPE dropout is not supported (inference is deterministic)", model.path("dropout"));
  t.ignore_merges = model.bool_or("ignore_merges", false);
  if (const json* norm = top.find("normalizer")) {
    const bool empty_sequence = norm->is_object() && norm->value("type", "") == "Sequence" &&
                                norm->contains("normalizers") && (*norm)["normalizers"].is_array() &&
                                (*norm)["normalizers"].empty();
    if (!empty_sequence)
      fail("{} is {}: normalizers are not supported for byte-level BPE", top.path("normalizer"), norm->dump().substr(0, 60));
  }

  // Vocabulary and added tokens: id -> (text, type).
  const json* vocab = model.find("vocab");
  if (vocab == nullptr || !vocab->is_object() || vocab->empty()) fail("{} is missing or empty", model.path("vocab"));
  std::map<int64_t, std::pair<std::string, int32_t>> by_id;
  for (const auto& [piece, idv] : vocab->items()) {
    if (!idv.is_number_unsigned() || idv.get<uint64_t>() >= static_cast<uint64_t>(detail::kMaxVocab))
      fail("{}['{}'] is {}, expected a token id below {}", model.path("vocab"), piece, idv.dump().substr(0, 40),
           detail::kMaxVocab);
    const int64_t id = idv.get<int64_t>();
    if (!by_id.emplace(id, std::make_pair(piece, kNormal)).second)
      fail("{}: id {} is given to both '{}' and '{}'", model.path("vocab"), id, by_id[id].first, piece);
  }
  if (const json* added = top.find("added_tokens")) {
    if (!added->is_array()) fail("{} is not a list", top.path("added_tokens"));
    for (size_t i = 0; i < added->size(); ++i) {
      const json& a = (*added)[i];
      if (!a.is_object()) fail("{}[{}] is not an object", top.path("added_tokens"), i);
      const JsonObject o{&a, fmt::format("{}[{}]", top.path("added_tokens"), i)};
      const int64_t id = o.require_int("id", 0, detail::kMaxVocab - 1);
      const std::string content = o.string_or("content", "");
      if (content.empty()) fail("{} is missing or empty", o.path("content"));
      for (const char* flag : {"lstrip", "rstrip", "single_word"}) {
        if (o.bool_or(flag, false)) fail("{} is true for '{}': not supported", o.path(flag), content);
      }
      const int32_t ty = o.bool_or("special", false) ? kControl : kUserDefined;
      const auto it = by_id.find(id);
      if (it != by_id.end() && it->second.first != content)
        fail("{}: id {} is '{}' here but '{}' in {}", o.where, id, content, it->second.first, model.path("vocab"));
      by_id[id] = {content, ty};
    }
  }
  const int64_t n = std::max<int64_t>(by_id.rbegin()->first + 1, min_vocab);
  t.tokens.resize(static_cast<size_t>(n));
  t.types.assign(static_cast<size_t>(n), kUnused);
  for (int64_t i = 0; i < n; ++i) t.tokens[static_cast<size_t>(i)] = fmt::format("[PAD{}]", i);
  std::map<std::string, int32_t> id_of;
  for (const auto& [id, entry] : by_id) {
    t.tokens[static_cast<size_t>(id)] = entry.first;
    t.types[static_cast<size_t>(id)] = entry.second;
    id_of[entry.first] = static_cast<int32_t>(id);
  }

  // Merges: "a b" strings (tokenizers < 0.20) or ["a", "b"] pairs; both sides and the result must be tokens.
  const json* merges = model.find("merges");
  if (merges == nullptr || !merges->is_array()) fail("{} is missing or not a list", model.path("merges"));
  t.merges.reserve(merges->size());
  for (size_t i = 0; i < merges->size(); ++i) {
    const json& m = (*merges)[i];
    std::string left, right;
    if (m.is_string()) {
      const std::string s = m.get<std::string>();
      const size_t sp = s.find(' ');
      if (sp == std::string::npos || sp == 0 || sp + 1 >= s.size() || s.find(' ', sp + 1) != std::string::npos)
        fail("{}[{}] is '{}', expected 'left right'", model.path("merges"), i, s);
      left = s.substr(0, sp);
      right = s.substr(sp + 1);
    } else if (m.is_array() && m.size() == 2 && m[0].is_string() && m[1].is_string()) {
      left = m[0].get<std::string>();
      right = m[1].get<std::string>();
      if (left.find(' ') != std::string::npos || right.find(' ') != std::string::npos)
        fail("{}[{}]: a side contains a space, which GGUF's 'left right' merges cannot store", model.path("merges"), i);
    } else {
      fail("{}[{}] is {}, expected 'left right' or [left, right]", model.path("merges"), i, m.dump().substr(0, 60));
    }
    for (const std::string* side : {&left, &right}) {
      if (id_of.count(*side) == 0) fail("{}[{}]: '{}' is not in the vocabulary", model.path("merges"), i, *side);
    }
    if (id_of.count(left + right) == 0)
      fail("{}[{}]: the merge result '{}' is not in the vocabulary", model.path("merges"), i, left + right);
    t.merges.push_back(left + " " + right);
  }

  const JsonObject pre = top.object("pre_tokenizer");
  add_steps(pre, t.pre_steps);
  bool has_byte_level = false;
  for (const auto& s : t.pre_steps) has_byte_level = has_byte_level || starts_with(s, "byte_level ");
  if (!has_byte_level) fail("{}: no ByteLevel step, so this is not a byte-level BPE tokenizer", pre.where);
  t.pre = llama_pre_name(t.pre_steps);

  // Special tokens and flags: tokenizer_config.json first, then special_tokens_map.json.
  std::optional<std::string> bos_name, eos_name, pad_name;
  for (const char* file : {"special_tokens_map.json", "tokenizer_config.json"}) {
    const auto p = dir / file;
    if (!std::filesystem::exists(p)) continue;
    const json cfg = detail::read_json_file(p);
    if (!cfg.is_object()) fail("{}: expected a JSON object", p.string());
    const JsonObject c{&cfg, p.string()};
    if (auto v = token_name(c, "bos_token")) bos_name = v;
    if (auto v = token_name(c, "eos_token")) eos_name = v;
    if (auto v = token_name(c, "pad_token")) pad_name = v;
    t.add_bos = c.bool_or("add_bos_token", t.add_bos);
    t.add_eos = c.bool_or("add_eos_token", t.add_eos);
  }
  const auto resolve = [&](const std::optional<std::string>& name, const char* what) -> std::optional<int32_t> {
    if (!name) return std::nullopt;
    const auto it = id_of.find(*name);
    if (it == id_of.end()) fail("{}: the {} token '{}' is not in {}", dir.string(), what, *name, path.string());
    return it->second;
  };
  t.bos = resolve(bos_name, "bos");
  t.eos = resolve(eos_name, "eos");
  t.pad = resolve(pad_name, "pad");
  return t;
}

void write_bpe_tokenizer(gguf::Writer& w, const BpeTokenizerData& t) {
  const auto strings = [](const std::vector<std::string>& v) {
    gguf::Array a;
    a.element_type = gguf::ValueType::STRING;
    for (const auto& s : v) a.items.push_back(gguf::Value{s});
    return gguf::Value{std::move(a)};
  };
  gguf::Array types;
  types.element_type = gguf::ValueType::INT32;
  for (const int32_t ty : t.types) types.items.push_back(gguf::Value{ty});
  w.set_string("tokenizer.ggml.model", "gpt2");
  w.set_string("tokenizer.ggml.pre", t.pre);
  w.set("tokenizer.ggml.tokens", strings(t.tokens));
  w.set("tokenizer.ggml.token_type", gguf::Value{std::move(types)});
  w.set("tokenizer.ggml.merges", strings(t.merges));
  if (t.bos) w.set_u32("tokenizer.ggml.bos_token_id", static_cast<uint32_t>(*t.bos));
  if (t.eos) w.set_u32("tokenizer.ggml.eos_token_id", static_cast<uint32_t>(*t.eos));
  if (t.pad) w.set_u32("tokenizer.ggml.padding_token_id", static_cast<uint32_t>(*t.pad));
  w.set_bool("tokenizer.ggml.add_bos_token", t.add_bos);
  w.set_bool("tokenizer.ggml.add_eos_token", t.add_eos);
  w.set("navee.tokenizer.pre_steps", strings(t.pre_steps));
  if (t.ignore_merges) w.set_bool("navee.tokenizer.ignore_merges", true);
}

}  // namespace navee::hf
