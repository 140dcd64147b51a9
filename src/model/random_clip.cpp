#include <navee/core/error.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/random_clip.hpp>

#include "model/random_weights.hpp"

#include <fmt/format.h>

namespace navee {

using random_weights::ModelBuilder;

namespace {

gguf::Value f32_array(std::initializer_list<float> v) {
  gguf::Array a;
  a.element_type = gguf::ValueType::FLOAT32;
  for (float x : v) a.items.push_back(gguf::Value{x});
  return gguf::Value{std::move(a)};
}

gguf::Value i32_array(std::initializer_list<int32_t> v) {
  gguf::Array a;
  a.element_type = gguf::ValueType::INT32;
  for (int32_t x : v) a.items.push_back(gguf::Value{x});
  return gguf::Value{std::move(a)};
}

}  // namespace

RandomClipSpec random_clip_preset(std::string_view name) {
  RandomClipSpec s;
  if (name == "vit-l-336") {
    s.name = "CLIP-ViT-L-336-shape";
    s.n_embd = 1024, s.n_ff = 4096, s.n_layer = 23, s.n_head = 16, s.n_out = 4096;
  } else if (name != "tiny") {
    fail("unknown mmproj shape '{}': expected tiny or vit-l-336", name);
  }
  return s;
}

uint64_t write_random_clip(const std::filesystem::path& path, const RandomClipSpec& s) {
  if (s.n_head <= 0 || s.n_embd % s.n_head != 0 || s.image_size % s.patch_size != 0)
    fail("random mmproj '{}': n_embd {} / heads {} or image {} / patch {} do not divide", s.name, s.n_embd, s.n_head,
         s.image_size, s.patch_size);
  ModelBuilder b(s.name, s.seed);
  auto& w = b.writer();
  w.set_string("general.architecture", "clip");
  w.set_string("general.name", s.name);
  w.set_bool("clip.has_text_encoder", false);
  w.set_bool("clip.has_vision_encoder", true);
  w.set_bool("clip.has_llava_projector", true);
  w.set_string("clip.projector_type", "mlp");
  w.set_u32("clip.vision.image_size", static_cast<uint32_t>(s.image_size));
  w.set_u32("clip.vision.patch_size", static_cast<uint32_t>(s.patch_size));
  w.set_u32("clip.vision.embedding_length", static_cast<uint32_t>(s.n_embd));
  w.set_u32("clip.vision.feed_forward_length", static_cast<uint32_t>(s.n_ff));
  w.set_u32("clip.vision.block_count", static_cast<uint32_t>(s.n_layer));
  w.set_u32("clip.vision.attention.head_count", static_cast<uint32_t>(s.n_head));
  w.set_f32("clip.vision.attention.layer_norm_epsilon", 1e-5f);
  w.set_u32("clip.vision.projection_dim", 768);  // as the legacy converter writes it, whatever the projector
  w.set("clip.vision.image_mean", f32_array({0.48145466f, 0.4578275f, 0.40821073f}));
  w.set("clip.vision.image_std", f32_array({0.26862954f, 0.26130258f, 0.27577711f}));
  w.set_bool("clip.use_gelu", false);
  if (s.anyres) {
    // LLaVA-1.6's grid (height, width pairs) and merge type.
    const auto t = static_cast<int32_t>(s.image_size);
    w.set("clip.vision.image_grid_pinpoints", i32_array({t, 2 * t, 2 * t, t, 2 * t, 2 * t, 3 * t, t, t, 3 * t}));
    w.set_string("clip.vision.image_aspect_ratio", "anyres");
    w.set_string("clip.vision.mm_patch_merge_type", "spatial_unpad");
  }

  const int64_t E = s.n_embd, P = s.patch_size, n_pos = (s.image_size / P) * (s.image_size / P) + 1;
  b.matrix("mm.0.weight", E, s.n_out, s.type);
  b.vector("mm.0.bias", s.n_out, 0.0f, 0.02f);
  b.matrix("mm.2.weight", s.n_out, s.n_out, s.type);
  b.vector("mm.2.bias", s.n_out, 0.0f, 0.02f);
  if (s.anyres) b.vector("model.image_newline", s.n_out, 0.0f, 0.5f);
  b.vector("v.class_embd", E, 0.0f, 0.5f);
  b.matrix("v.patch_embd.weight", P * P * 3, E, s.type, {P, P, 3, E});
  b.matrix("v.position_embd.weight", E, n_pos, s.type);
  b.norm("v.pre_ln.weight", E);
  b.vector("v.pre_ln.bias", E, 0.0f, 0.02f);
  for (int i = 0; i < s.n_layer; ++i) {
    const std::string p = fmt::format("v.blk.{}.", i);
    for (const char* t : {"attn_q", "attn_k", "attn_v", "attn_out"}) {
      b.matrix(p + t + ".weight", E, E, s.type);
      b.vector(p + t + ".bias", E, 0.0f, 0.02f);
    }
    b.norm(p + "ln1.weight", E);
    b.vector(p + "ln1.bias", E, 0.0f, 0.02f);
    // The legacy converter's names: fc1 (E -> n_ff) as ffn_down, fc2 (n_ff -> E) as ffn_up.
    b.matrix(p + "ffn_down.weight", E, s.n_ff, s.type);
    b.vector(p + "ffn_down.bias", s.n_ff, 0.0f, 0.02f);
    b.matrix(p + "ffn_up.weight", s.n_ff, E, s.type);
    b.vector(p + "ffn_up.bias", E, 0.0f, 0.02f);
    b.norm(p + "ln2.weight", E);
    b.vector(p + "ln2.bias", E, 0.0f, 0.02f);
  }
  w.write(path);
  return std::filesystem::file_size(path);
}

}  // namespace navee
