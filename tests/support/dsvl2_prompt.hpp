#pragma once
// A golden DeepSeek-VL2 prompt (../shared/golden/deepseek_vl2/CKPT/CASE): its ids and where its <image>
// tokens sit, and running it through a decoder session with some image rows in their place.

#include "support/shared_data.hpp"

#include <navee/model/decoder_session.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

namespace navee::test {

struct Dsvl2Prompt {
  std::vector<int32_t> ids;
  size_t image_first = 0, image_end = 0;  // the <image> tokens' [first, end); equal for a text prompt
  std::string image_case;                 // the image case whose rows fill them ("tile336", ...), or empty
};

inline Dsvl2Prompt dsvl2_prompt(const std::filesystem::path& case_dir) {
  Dsvl2Prompt p;
  p.ids = read_ids_file(case_dir / "prompt_ids.txt");
  std::string name = case_dir.filename().string();
  if (name.starts_with("exit_k2_")) name = name.substr(8);  // exit_k2_tile336 shares tile336's image
  if (name == "text") return p;
  std::ifstream in(case_dir.parent_path() / name / "meta.json");
  const auto meta = nlohmann::json::parse(in);
  p.image_first = meta.at("image_token_positions")[0].get<size_t>();
  p.image_end = meta.at("image_token_positions")[1].get<size_t>();
  p.image_case = name;
  return p;
}

// Logits at every position (req.logits applies to each part): ids before the image, `image_rows`, the rest.
inline std::vector<float> eval_dsvl2_prompt(DecoderSession& s, const Dsvl2Prompt& p, std::span<const float> image_rows,
                                            const EvalRequest& req) {
  if (p.image_case.empty()) return s.eval_tokens(p.ids, req);
  std::vector<float> logits = s.eval_tokens(std::span(p.ids).subspan(0, p.image_first), req);
  const auto append = [&](const std::vector<float>& more) { logits.insert(logits.end(), more.begin(), more.end()); };
  append(s.eval_embeddings(image_rows, static_cast<int64_t>(p.image_end - p.image_first), req));
  append(s.eval_tokens(std::span(p.ids).subspan(p.image_end), req));
  return logits;
}

}  // namespace navee::test
