#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/clip_hparams.hpp>

#include <algorithm>
#include <cmath>

namespace navee {

namespace {

int64_t positive(const gguf::Reader& f, const std::string& key, int64_t max) {
  const int64_t v = f.require_int(key);
  if (v <= 0 || v > max) fail("{}: metadata '{}' = {}: expected 1 .. {}", f.display_name(), key, v, max);
  return v;
}

std::array<float, 3> rgb(const gguf::Reader& f, const std::string& key) {
  const gguf::Array& a = f.require_array(key);
  if (a.items.size() != 3)
    fail("{}: metadata '{}' has {} values, expected 3 (R, G, B)", f.display_name(), key, a.items.size());
  std::array<float, 3> out{};
  for (size_t i = 0; i < 3; ++i) {
    const auto v = a.items[i].as_float();
    if (!v || !std::isfinite(*v)) fail("{}: metadata '{}'[{}] is not a finite number", f.display_name(), key, i);
    out[i] = static_cast<float>(*v);
  }
  return out;
}

// DeepSeek-VL2's SigLIP tower and tiling (docs/deepseek-vl2.md, mmproj keys): no CLS token, every block
// runs, then the final LayerNorm.
void read_deepseek_vl2(const gguf::Reader& f, ClipHparams& hp) {
  hp.projector = ClipProjector::DeepseekVl2;
  hp.class_embd = false;
  hp.activation = ClipActivation::GeluTanh;
  const std::string p = "clip.vision.deepseek_vl2.";
  if (const auto v = f.get_string(p + "tile_tag"); v && *v != "2D")
    fail("{}: metadata '{}tile_tag' is '{}': navee supports only '2D'", f.display_name(), p, *v);
  if (const auto v = f.get_string(p + "global_view_pos"); v && *v != "head")
    fail("{}: metadata '{}global_view_pos' is '{}': navee supports only 'head'", f.display_name(), p, *v);
  hp.dsvl2.downsample = static_cast<int>(f.get_int(p + "downsample_ratio").value_or(2));
  if (hp.dsvl2.downsample < 1 || hp.dsvl2.downsample > 8)
    fail("{}: metadata '{}downsample_ratio' = {}: expected 1 .. 8", f.display_name(), p, hp.dsvl2.downsample);
  const gguf::Array& c = f.require_array(p + "candidate_resolutions");
  if (c.items.empty() || c.items.size() % 2 != 0)
    fail("{}: metadata '{}candidate_resolutions' has {} values, expected width, height pairs", f.display_name(), p,
         c.items.size());
  for (size_t i = 0; i < c.items.size(); i += 2) {
    std::array<int, 2> wh{};
    for (size_t j = 0; j < 2; ++j) {
      const auto v = c.items[i + j].as_int();
      if (!v || *v <= 0 || *v % hp.image_size != 0 || *v > 64 * hp.image_size)
        fail("{}: metadata '{}candidate_resolutions'[{}] must be a positive multiple of image_size {} (at most 64 "
             "tiles per side)",
             f.display_name(), p, i + j, hp.image_size);
      wh[j] = static_cast<int>(*v);
    }
    hp.dsvl2.candidates.push_back(wh);
  }
  if (const gguf::Array* pad = f.get_array(p + "pad_color")) {
    if (pad->items.size() != 3) fail("{}: metadata '{}pad_color' needs 3 values (R, G, B)", f.display_name(), p);
    for (size_t i = 0; i < 3; ++i) {
      const auto v = pad->items[i].as_int();
      if (!v || *v < 0 || *v > 255) fail("{}: metadata '{}pad_color'[{}] must be 0 .. 255", f.display_name(), p, i);
      hp.dsvl2.pad_color[i] = static_cast<uint8_t>(*v);
    }
  } else {
    // The reference's tuple(int(x * 255) for x in image_mean).
    for (size_t i = 0; i < 3; ++i)
      hp.dsvl2.pad_color[i] = static_cast<uint8_t>(std::clamp(hp.image_mean[i] * 255.0f, 0.0f, 255.0f));
  }
}

}  // namespace

int ClipHparams::blocks_to_run() const {
  return feature_layers.empty() ? n_layer : *std::max_element(feature_layers.begin(), feature_layers.end());
}

ClipHparams ClipHparams::from_gguf(const gguf::Reader& f) {
  const std::string arch = f.require_string("general.architecture");
  if (arch != "clip")
    fail("{}: general.architecture is '{}'; an mmproj file has 'clip'", f.display_name(), arch);
  if (f.get_bool("clip.has_vision_encoder") == false)
    fail("{}: clip.has_vision_encoder is false: the file holds no vision encoder", f.display_name());

  ClipHparams hp;
  constexpr int64_t kMaxDim = int64_t{1} << 16;
  hp.image_size = positive(f, "clip.vision.image_size", 8192);
  hp.patch_size = positive(f, "clip.vision.patch_size", 1024);
  // deepseek-vl2's SigLIP-384/14 uses 27 whole patches per side and ignores the rest (timm, no padding).
  const std::string proj = f.get_string("clip.projector_type").value_or("mlp");
  if (hp.image_size % hp.patch_size != 0 && proj != "deepseek-vl2")
    fail("{}: clip.vision.image_size {} is not a multiple of clip.vision.patch_size {}", f.display_name(),
         hp.image_size, hp.patch_size);
  hp.n_embd = positive(f, "clip.vision.embedding_length", kMaxDim);
  hp.n_ff = positive(f, "clip.vision.feed_forward_length", kMaxDim * 4);
  hp.n_layer = static_cast<int>(positive(f, "clip.vision.block_count", 1024));
  hp.n_head = static_cast<int>(positive(f, "clip.vision.attention.head_count", 1024));
  if (hp.n_embd % hp.n_head != 0)
    fail("{}: clip.vision.embedding_length {} is not a multiple of clip.vision.attention.head_count {}",
         f.display_name(), hp.n_embd, hp.n_head);
  hp.head_dim = static_cast<int>(hp.n_embd / hp.n_head);
  hp.eps = static_cast<float>(f.get_float("clip.vision.attention.layer_norm_epsilon").value_or(1e-5));
  if (!(hp.eps > 0.0f) || !std::isfinite(hp.eps))
    fail("{}: clip.vision.attention.layer_norm_epsilon must be a positive number", f.display_name());
  hp.projection_dim = f.get_int("clip.vision.projection_dim").value_or(0);
  hp.image_mean = rgb(f, "clip.vision.image_mean");
  hp.image_std = rgb(f, "clip.vision.image_std");
  for (size_t i = 0; i < 3; ++i)
    if (!(hp.image_std[i] > 0.0f))
      fail("{}: clip.vision.image_std[{}] = {}: expected a positive number", f.display_name(), i, hp.image_std[i]);

  if (const gguf::Array* fl = f.get_array("clip.vision.feature_layer")) {
    if (fl->items.empty()) fail("{}: clip.vision.feature_layer is an empty array", f.display_name());
    for (size_t i = 0; i < fl->items.size(); ++i) {
      const auto v = fl->items[i].as_int();
      if (!v || *v < 0 || *v > hp.n_layer)
        fail("{}: clip.vision.feature_layer[{}] must be an integer in 0 .. clip.vision.block_count {} (the hidden "
             "state after that many blocks)",
             f.display_name(), i, hp.n_layer);
      hp.feature_layers.push_back(static_cast<int>(*v));
    }
  } else {
    hp.feature_layers = {hp.n_layer};
  }

  const bool use_gelu = f.get_bool("clip.use_gelu").value_or(false);
  const bool use_silu = f.get_bool("clip.use_silu").value_or(false);
  if (use_gelu && use_silu) fail("{}: clip.use_gelu and clip.use_silu are both true", f.display_name());
  hp.activation = use_gelu ? ClipActivation::Gelu : use_silu ? ClipActivation::Silu : ClipActivation::QuickGelu;

  // Legacy LLaVA files may lack the key; llama.cpp then assumes "mlp".
  if (proj == "mlp") hp.projector = ClipProjector::Mlp;
  else if (proj == "mlp_norm") hp.projector = ClipProjector::MlpNorm;
  else if (proj == "deepseek-vl2") read_deepseek_vl2(f, hp);
  else
    fail("{}: clip.projector_type '{}' is not supported (navee runs 'mlp', 'mlp_norm' and 'deepseek-vl2')",
         f.display_name(), proj);
  return hp;
}

}  // namespace navee
