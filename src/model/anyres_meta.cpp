// meta.json for an anyres image: the same keys, in the same order, as the golden files, so that a
// geometry written by navee can be compared with the reference by any JSON tool.

#include <navee/model/anyres.hpp>

#include <fmt/format.h>

namespace navee {
namespace {

// A JSON string literal: quotes, backslashes and control characters escaped; other bytes (UTF-8 file
// names) pass through.
std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      out += fmt::format("\\u{:04x}", u);
    } else {
      out += ch;
    }
  }
  out += '"';
  return out;
}

}  // namespace

std::string anyres_meta_json(const AnyresGeometry& g, std::string_view image_name, int64_t n_embd) {
  return fmt::format(
      "{{\n"
      " \"image\": {},\n"
      " \"width\": {},\n"
      " \"height\": {},\n"
      " \"best_resolution_hw\": [{}, {}],\n"
      " \"resized_hw\": [{}, {}],\n"
      " \"grid_hw\": [{}, {}],\n"
      " \"unpadded_rows\": {},\n"
      " \"unpadded_cols\": {},\n"
      " \"n_tiles_with_base\": {},\n"
      " \"n_tokens\": {},\n"
      " \"n_embd\": {}\n"
      "}}\n",
      json_string(image_name), g.width, g.height, g.best_resolution_hw.height, g.best_resolution_hw.width,
      g.resized_hw.height, g.resized_hw.width, g.grid_hw.height, g.grid_hw.width, g.unpadded_rows, g.unpadded_cols,
      g.n_tiles_with_base, g.n_tokens, n_embd);
}

}  // namespace navee
