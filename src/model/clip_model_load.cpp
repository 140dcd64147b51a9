// Loading an mmproj file: every tensor checked for presence, type and shape (ggml order in messages),
// weights kept as views into the map.
#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/clip_model.hpp>

#include "model/weight_views.hpp"

#include <fmt/format.h>

namespace navee {

namespace {

using weights::as_matrix;
using weights::find_checked;
using weights::matrix;

NormWeight vec(const gguf::Reader& f, const std::string& name, int64_t n) { return weights::vector(f, name, n); }

NormWeight optional_vec(const gguf::Reader& f, const std::string& name, int64_t n) {
  return f.find_tensor(name) != nullptr ? vec(f, name, n) : NormWeight{};
}

ClipLinear linear(const gguf::Reader& f, const std::string& prefix, int64_t in, int64_t out) {
  return {matrix(f, prefix + ".weight", in, out), optional_vec(f, prefix + ".bias", out)};
}

ClipNorm norm(const gguf::Reader& f, const std::string& prefix, int64_t n) {
  return {vec(f, prefix + ".weight", n), vec(f, prefix + ".bias", n)};
}

ClipNorm optional_norm(const gguf::Reader& f, const std::string& prefix, int64_t n) {
  return f.find_tensor(prefix + ".weight") != nullptr ? norm(f, prefix, n) : ClipNorm{};
}

// The MLP pair of a block. Standard files: ffn_up = fc1 [n_embd -> n_ff], ffn_down = fc2. Legacy files
// store them the other way round; the shapes decide (when n_ff == n_embd they cannot, and the standard
// naming is assumed).
void load_mlp(const gguf::Reader& f, const std::string& p, const ClipHparams& hp, ClipBlock& b) {
  const gguf::TensorInfo* down = f.find_tensor(p + "ffn_down.weight");
  const bool legacy = down != nullptr && hp.n_ff != hp.n_embd && down->ne.size() == 2 && down->ne[0] == hp.n_embd &&
                      down->ne[1] == hp.n_ff;
  const std::string fc1 = p + (legacy ? "ffn_down" : "ffn_up");
  const std::string fc2 = p + (legacy ? "ffn_up" : "ffn_down");
  b.fc1 = linear(f, fc1, hp.n_embd, hp.n_ff);
  b.fc2 = linear(f, fc2, hp.n_ff, hp.n_embd);
}

}  // namespace

// Friend of ClipVisionModel: fills its private members.
struct ClipLoader {
  static std::shared_ptr<ClipVisionModel> load(std::shared_ptr<const gguf::Reader> file) {
    const gguf::Reader& f = *file;
    std::shared_ptr<ClipVisionModel> m(new ClipVisionModel());
    m->file_ = file;
    m->hp_ = ClipHparams::from_gguf(f);
    const ClipHparams& hp = m->hp_;
    const int64_t e = hp.n_embd;
    const int64_t ps = hp.patch_size;

    const auto& patch = find_checked(f, "v.patch_embd.weight", {ps, ps, 3, e});
    m->patch_embd_ = as_matrix(f, patch, ps * ps * 3, e);
    m->patch_bias_ = optional_vec(f, "v.patch_embd.bias", e);
    if (hp.class_embd) m->class_embd_ = vec(f, "v.class_embd", e);
    m->position_embd_ = matrix(f, "v.position_embd.weight", e, hp.n_positions());
    m->pre_ln_ = optional_norm(f, "v.pre_ln", e);
    // SigLIP's final LayerNorm is part of its output (deepseek-vl2).
    m->post_ln_ = hp.projector == ClipProjector::DeepseekVl2 ? norm(f, "v.post_ln", e) : optional_norm(f, "v.post_ln", e);

    // Only the blocks the feature layers need; a file may store more.
    m->blocks_.resize(static_cast<size_t>(hp.blocks_to_run()));
    for (int i = 0; i < hp.blocks_to_run(); ++i) {
      const std::string p = fmt::format("v.blk.{}.", i);
      ClipBlock& b = m->blocks_[static_cast<size_t>(i)];
      b.ln1 = norm(f, p + "ln1", e);
      b.ln2 = norm(f, p + "ln2", e);
      b.q = linear(f, p + "attn_q", e, e);
      b.k = linear(f, p + "attn_k", e, e);
      b.v = linear(f, p + "attn_v", e, e);
      b.out = linear(f, p + "attn_out", e, e);
      load_mlp(f, p, hp, b);
    }

    // The projector's widths come from its tensors: legacy files write projection_dim 768 regardless.
    // deepseek-vl2's projector reads 2x2 unfolded patches: 4 x n_embd features.
    const int64_t in = hp.projector == ClipProjector::DeepseekVl2
                           ? e * hp.dsvl2.downsample * hp.dsvl2.downsample
                           : e * static_cast<int64_t>(hp.feature_layers.size());
    const char* first = "mm.0.weight";
    const gguf::TensorInfo* t0 = f.find_tensor(first);
    if (t0 == nullptr) fail("{}: tensor '{}' is missing (expected shape [{}, n_hidden])", f.display_name(), first, in);
    if (t0->ne.size() != 2 || t0->ne[0] != in)
      fail("{}: tensor '{}' has shape {}, expected [{}, n_hidden]", f.display_name(), first, t0->shape_string(), in);
    const int64_t hidden = t0->ne[1];
    const std::string second = hp.projector == ClipProjector::MlpNorm ? "mm.3" : "mm.2";
    const gguf::TensorInfo* t2 = f.find_tensor(second + ".weight");
    if (t2 == nullptr)
      fail("{}: tensor '{}.weight' is missing (expected shape [{}, n_output])", f.display_name(), second, hidden);
    if (t2->ne.size() != 2 || t2->ne[0] != hidden)
      fail("{}: tensor '{}.weight' has shape {}, expected [{}, n_output]", f.display_name(), second,
           t2->shape_string(), hidden);
    m->n_out_ = t2->ne[1];
    m->mm_a_ = linear(f, "mm.0", in, hidden);
    m->mm_b_ = linear(f, second, hidden, m->n_out_);
    if (hp.projector == ClipProjector::MlpNorm) {
      m->mm_norm_a_ = norm(f, "mm.1", hidden);
      m->mm_norm_b_ = norm(f, "mm.4", m->n_out_);
    }

    if (f.find_tensor("model.image_newline") != nullptr) m->image_newline_ = vec(f, "model.image_newline", m->n_out_);
    else m->image_newline_ = optional_vec(f, "v.image_newline", m->n_out_);
    if (hp.projector == ClipProjector::DeepseekVl2) {
      if (m->image_newline_.n == 0) m->image_newline_ = vec(f, "v.image_newline", m->n_out_);  // names what is missing
      m->view_separator_ = vec(f, "v.view_seperator", m->n_out_);
    }
    return m;
  }
};

std::shared_ptr<const ClipVisionModel> ClipVisionModel::load(const std::filesystem::path& path,
                                                             GemmPrecision precision) {
  return from_reader(gguf::Reader::open(path), precision);
}

std::shared_ptr<const ClipVisionModel> ClipVisionModel::from_reader(std::shared_ptr<const gguf::Reader> file,
                                                                    GemmPrecision precision) {
  auto m = ClipLoader::load(std::move(file));
  m->precision_ = precision;
  return m;
}

std::optional<std::span<const float>> ClipVisionModel::view_separator() const {
  if (view_separator_.n == 0) return std::nullopt;
  return std::span<const float>(view_separator_.data, static_cast<size_t>(view_separator_.n));
}

std::optional<std::span<const float>> ClipVisionModel::image_newline() const {
  if (image_newline_.n == 0) return std::nullopt;
  return std::span<const float>(image_newline_.data, static_cast<size_t>(image_newline_.n));
}

}  // namespace navee
