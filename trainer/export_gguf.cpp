#include "export_gguf.hpp"

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/demo_vocabulary.hpp>
#include <navee/model/image_preprocess.hpp>

#include <cstring>
#include <vector>

namespace navee::trainer {

namespace {

gguf::Value f32_array(std::initializer_list<float> v) {
  gguf::Array a;
  a.element_type = gguf::ValueType::FLOAT32;
  for (float x : v) a.items.push_back(gguf::Value{x});
  return gguf::Value{std::move(a)};
}

// One tensor into the writer: GGUF's ne is torch's shape reversed (rows of the last dimension).
void add(gguf::Writer& w, const std::string& name, const torch::Tensor& t, DType type, std::vector<int64_t> ne = {}) {
  const torch::Tensor data = t.detach().to(torch::kFloat32).contiguous();
  if (ne.empty())
    for (int64_t d = data.dim() - 1; d >= 0; --d) ne.push_back(data.size(d));
  const int64_t cols = ne[0];
  const int64_t rows = data.numel() / cols;
  DType stored = data.dim() < 2 ? DType::F32 : type;
  if (cols % dtype_info(stored).block_elems != 0) stored = DType::F16;
  const size_t row_bytes = dtype_row_bytes(stored, cols);
  std::vector<std::byte> bytes(row_bytes * static_cast<size_t>(rows));
  const float* src = data.data_ptr<float>();
  for (int64_t r = 0; r < rows; ++r)
    if (!quantize_row(stored, src + r * cols, bytes.data() + static_cast<size_t>(r) * row_bytes, cols))
      fail("export: no quantizer for {} (tensor '{}')", dtype_name(stored), name);
  w.add_tensor(name, std::move(ne), stored, bytes);
}

void set_common(gguf::Writer& w, const std::string& arch, const ExportInfo& info) {
  w.set_string("general.architecture", arch);
  w.set_string("general.name", info.name);
  if (!info.description.empty()) w.set_string("general.description", info.description);
  w.set_string("general.license", "Apache-2.0");
}

}  // namespace

uint64_t write_text_gguf(const std::filesystem::path& path, TinyVlm& model, DType type, const ExportInfo& info) {
  const TinyVlmShape& s = model->shape;
  gguf::Writer w;
  set_common(w, "llama", info);
  w.set_u32("llama.context_length", 512);
  w.set_u32("llama.embedding_length", static_cast<uint32_t>(s.t_embd));
  w.set_u32("llama.block_count", static_cast<uint32_t>(s.t_layers));
  w.set_u32("llama.feed_forward_length", static_cast<uint32_t>(s.t_ff));
  w.set_u32("llama.attention.head_count", static_cast<uint32_t>(s.t_heads));
  w.set_u32("llama.attention.head_count_kv", static_cast<uint32_t>(s.t_heads));
  w.set_u32("llama.rope.dimension_count", static_cast<uint32_t>(s.t_embd / s.t_heads));
  w.set_f32("llama.rope.freq_base", static_cast<float>(s.rope_base));
  w.set_f32("llama.attention.layer_norm_rms_epsilon", static_cast<float>(s.rms_eps));
  w.set_u32("general.quantization_version", 2);
  set_tokenizer_metadata(w, demo_vocabulary());
  for (const auto& [name, t] : model->gguf_tensors())
    if (name.rfind("v.", 0) != 0 && name.rfind("mm.", 0) != 0) add(w, name, t, type);
  w.write(path);
  return std::filesystem::file_size(path);
}

uint64_t write_mmproj_gguf(const std::filesystem::path& path, TinyVlm& model, DType type, const ExportInfo& info) {
  const TinyVlmShape& s = model->shape;
  const ImageNormalization norm;  // OpenAI CLIP's mean and std: what the trainer normalised with
  gguf::Writer w;
  set_common(w, "clip", info);
  w.set_bool("clip.has_text_encoder", false);
  w.set_bool("clip.has_vision_encoder", true);
  w.set_bool("clip.has_llava_projector", true);
  w.set_string("clip.projector_type", "mlp");
  w.set_u32("clip.vision.image_size", static_cast<uint32_t>(s.image_size));
  w.set_u32("clip.vision.patch_size", static_cast<uint32_t>(s.patch_size));
  w.set_u32("clip.vision.embedding_length", static_cast<uint32_t>(s.v_embd));
  w.set_u32("clip.vision.feed_forward_length", static_cast<uint32_t>(s.v_ff));
  w.set_u32("clip.vision.block_count", static_cast<uint32_t>(s.v_layers));
  w.set_u32("clip.vision.attention.head_count", static_cast<uint32_t>(s.v_heads));
  w.set_f32("clip.vision.attention.layer_norm_epsilon", static_cast<float>(s.v_eps));
  w.set_u32("clip.vision.projection_dim", static_cast<uint32_t>(s.t_embd));
  w.set("clip.vision.image_mean", f32_array({norm.mean[0], norm.mean[1], norm.mean[2]}));
  w.set("clip.vision.image_std", f32_array({norm.std[0], norm.std[1], norm.std[2]}));
  w.set_bool("clip.use_gelu", false);  // quick-GELU in the tower, as OpenAI's CLIP
  // Original LLaVA-1.5's image_aspect_ratio: the frame is padded to a square, never cropped, so that a tall
  // traffic-light crop keeps all its lamps (navee reads it: model/llava_image.hpp llava15_mode_of).
  w.set_string("clip.vision.image_aspect_ratio", "pad");
  const int64_t p = s.patch_size;
  for (const auto& [name, t] : model->gguf_tensors()) {
    if (name.rfind("v.", 0) != 0 && name.rfind("mm.", 0) != 0) continue;
    if (name == "v.patch_embd.weight") add(w, name, t, type, {p, p, 3, s.v_embd});  // the conv kernel's shape
    else add(w, name, t, type);
  }
  w.write(path);
  return std::filesystem::file_size(path);
}

void load_gguf_weights(TinyVlm& model, const std::filesystem::path& text, const std::filesystem::path& mmproj) {
  const auto text_file = gguf::Reader::open(text);
  const auto mmproj_file = gguf::Reader::open(mmproj);
  torch::NoGradGuard no_grad;
  for (auto& [name, param] : model->gguf_tensors()) {
    const bool vision = name.rfind("v.", 0) == 0 || name.rfind("mm.", 0) == 0;
    const gguf::Reader& f = vision ? *mmproj_file : *text_file;
    const gguf::TensorInfo& t = f.require_tensor(name);
    int64_t n = 1;
    for (int64_t d : t.ne) n *= d;
    if (n != param.numel())
      fail("{}: tensor '{}' holds {} values, the model's parameter {}", f.display_name(), name, n, param.numel());
    const int64_t cols = t.ne.at(0);
    const size_t row_bytes = dtype_row_bytes(t.type, cols);
    const auto bytes = f.tensor_data(t);
    if (bytes.size() < row_bytes * static_cast<size_t>(n / cols))
      fail("{}: tensor '{}' is shorter than its shape", f.display_name(), name);
    std::vector<float> values(static_cast<size_t>(n));
    for (int64_t r = 0; r < n / cols; ++r)
      dequantize_row(t.type, bytes.data() + static_cast<size_t>(r) * row_bytes, values.data() + r * cols, cols);
    // gguf_tensors() hands out detached views of the parameters' storage: copying into them sets the weights.
    param.copy_(torch::from_blob(values.data(), param.sizes(), torch::kFloat32));
  }
}

TinyVlmShape shape_of_gguf(const std::filesystem::path& text, const std::filesystem::path& mmproj) {
  const auto t = gguf::Reader::open(text);
  const auto m = gguf::Reader::open(mmproj);
  auto u32 = [](const gguf::Reader& f, const char* key) { return f.require_int(key); };
  TinyVlmShape s;
  s.image_size = u32(*m, "clip.vision.image_size");
  s.patch_size = u32(*m, "clip.vision.patch_size");
  s.v_embd = u32(*m, "clip.vision.embedding_length");
  s.v_ff = u32(*m, "clip.vision.feed_forward_length");
  s.v_layers = u32(*m, "clip.vision.block_count");
  s.v_heads = u32(*m, "clip.vision.attention.head_count");
  s.t_embd = u32(*t, "llama.embedding_length");
  s.t_ff = u32(*t, "llama.feed_forward_length");
  s.t_layers = u32(*t, "llama.block_count");
  s.t_heads = u32(*t, "llama.attention.head_count");
  s.n_vocab = t->require_tensor("token_embd.weight").ne.at(1);
  return s;
}

Tokenizer demo_tokenizer(const std::filesystem::path& scratch_dir) {
  std::filesystem::create_directories(scratch_dir);
  const auto path = scratch_dir / "demo-vocabulary.gguf";
  gguf::Writer w;
  w.set_string("general.architecture", "llama");
  set_tokenizer_metadata(w, demo_vocabulary());
  w.write(path);
  return Tokenizer::from_gguf(*gguf::Reader::open(path));
}

}  // namespace navee::trainer
