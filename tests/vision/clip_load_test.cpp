// Loading mmproj files: defective ones are refused with messages that name the tensor or key and what was
// expected; the standard and legacy ffn naming and the mlp_norm projector load. Each case is the
// LLaVA-1.6 fixture rewritten with one change.
#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/clip_model.hpp>

#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace navee {
namespace {

constexpr const char* kFixture = "fixtures/models/tiny-llava16-mmproj-f16.gguf";

struct Edit {
  std::function<bool(const std::string& key)> drop_key = [](const std::string&) { return false; };
  std::function<bool(const std::string& name)> drop_tensor = [](const std::string&) { return false; };
  std::vector<std::pair<std::string, gguf::Value>> set;
  // Replace one tensor's shape (same element count) by another.
  std::string reshape;
  std::vector<int64_t> new_shape;
};

// Loads the fixture rewritten by `edit`; returns the error message, or nullopt when it loads.
std::optional<std::string> load_edited(const Edit& edit) {
  const auto src = gguf::Reader::open(test::shared_path(kFixture));
  gguf::Writer w;
  for (const auto& [key, value] : src->metadata())
    if (!edit.drop_key(key)) w.set(key, value);
  for (const auto& [key, value] : edit.set) w.set(key, value);
  for (const auto& t : src->tensors()) {
    if (edit.drop_tensor(t.name)) continue;
    w.add_tensor(t.name, t.name == edit.reshape ? edit.new_shape : t.ne, t.type, src->tensor_data(t));
  }
  const std::vector<std::byte> bytes = w.to_bytes();
  try {
    ClipVisionModel::from_reader(gguf::Reader::from_bytes(bytes, "edited.gguf"));
  } catch (const Error& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

TEST(ClipErrors, UneditedFixtureLoads) {
  NAVEE_REQUIRE_SHARED(kFixture);
  EXPECT_EQ(load_edited({}), std::nullopt);
}

TEST(ClipErrors, MissingTensorIsNamed) {
  NAVEE_REQUIRE_SHARED(kFixture);
  Edit e;
  e.drop_tensor = [](const std::string& n) { return n == "v.blk.1.attn_k.weight"; };
  const auto msg = load_edited(e);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("'v.blk.1.attn_k.weight' is missing"), std::string::npos) << *msg;
  EXPECT_NE(msg->find("[64, 64]"), std::string::npos) << *msg;
}

TEST(ClipErrors, WrongShapeIsNamedWithTheExpectedOne) {
  NAVEE_REQUIRE_SHARED(kFixture);
  Edit e;
  e.reshape = "v.position_embd.weight";
  e.new_shape = {577, 64};
  const auto msg = load_edited(e);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("'v.position_embd.weight' has shape [577, 64], expected [64, 577]"), std::string::npos) << *msg;
}

TEST(ClipErrors, UnknownProjectorTypeListsTheSupportedOnes) {
  NAVEE_REQUIRE_SHARED(kFixture);
  Edit e;
  e.set.push_back({"clip.projector_type", gguf::Value{std::string("resampler")}});
  const auto msg = load_edited(e);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("clip.projector_type 'resampler'"), std::string::npos) << *msg;
  EXPECT_NE(msg->find("'mlp', 'mlp_norm' and 'deepseek-vl2'"), std::string::npos) << *msg;
}

TEST(ClipErrors, MissingRequiredKeyIsNamed) {
  NAVEE_REQUIRE_SHARED(kFixture);
  Edit e;
  e.drop_key = [](const std::string& k) { return k == "clip.vision.patch_size"; };
  const auto msg = load_edited(e);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("clip.vision.patch_size"), std::string::npos) << *msg;
}

TEST(ClipErrors, FeatureLayerBeyondTheStoredBlocksIsRefused) {
  NAVEE_REQUIRE_SHARED(kFixture);
  Edit e;
  gguf::Array fl{gguf::ValueType::INT32, {gguf::Value{int32_t{4}}}};
  e.set.push_back({"clip.vision.feature_layer", gguf::Value{fl}});
  const auto msg = load_edited(e);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("clip.vision.feature_layer[0]"), std::string::npos) << *msg;
}

TEST(ClipErrors, NotAClipFileIsRefused) {
  NAVEE_REQUIRE_SHARED(kFixture);
  Edit e;
  e.set.push_back({"general.architecture", gguf::Value{std::string("llama")}});
  const auto msg = load_edited(e);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("general.architecture is 'llama'"), std::string::npos) << *msg;
}

// A standard (non-legacy) layout — fc1 stored as ffn_up — loads too, and gives the same numbers.
TEST(ClipErrors, StandardFfnNamingIsRecognisedByShape) {
  NAVEE_REQUIRE_SHARED(kFixture);
  const auto src = gguf::Reader::open(test::shared_path(kFixture));
  gguf::Writer w;
  for (const auto& [key, value] : src->metadata()) w.set(key, value);
  for (const auto& t : src->tensors()) {
    std::string name = t.name;
    if (const auto p = name.find("ffn_down"); p != std::string::npos) name.replace(p, 8, "ffn_up");
    else if (const auto q = name.find("ffn_up"); q != std::string::npos) name.replace(q, 6, "ffn_down");
    w.add_tensor(name, t.ne, t.type, src->tensor_data(t));
  }
  const std::vector<std::byte> bytes = w.to_bytes();
  const auto swapped = ClipVisionModel::from_reader(gguf::Reader::from_bytes(bytes, "standard.gguf"));
  const auto legacy = ClipVisionModel::from_reader(src);
  for (int i = 0; i < legacy->hparams().n_layer; ++i) {
    EXPECT_EQ(swapped->block(i).fc1.w.rows, 256);
    EXPECT_EQ(legacy->block(i).fc1.w.rows, 256);
    EXPECT_EQ(legacy->block(i).fc1.w.cols, 64);
  }
  ThreadPool pool(1);
  std::vector<float> pixels(static_cast<size_t>(legacy->tile_floats()));
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<float>(i % 251) / 125.0f - 1.0f;
  EXPECT_EQ(legacy->encode(pixels, 1, pool), swapped->encode(pixels, 1, pool));
}

TEST(ClipErrors, WrongPixelCountIsRefused) {
  NAVEE_REQUIRE_SHARED(kFixture);
  const auto m = ClipVisionModel::load(test::shared_path(kFixture));
  ThreadPool pool(1);
  std::vector<float> pixels(100);
  EXPECT_THROW(m->encode(pixels, 1, pool), Error);
}

}  // namespace
}  // namespace navee

namespace navee {
namespace {

// The fixture turned into an `mlp_norm` projector: mm.2 renamed mm.3, unit LayerNorms mm.1 / mm.4 added.
// With weight 1 and bias 0 the final LayerNorm leaves every output row with mean 0 and variance ~1.
std::vector<std::byte> mlp_norm_file(bool with_last_norm) {
  const auto src = gguf::Reader::open(test::shared_path(kFixture));
  gguf::Writer w;
  for (const auto& [key, value] : src->metadata()) w.set(key, value);
  w.set_string("clip.projector_type", "mlp_norm");
  for (const auto& t : src->tensors()) {
    std::string name = t.name;
    if (name.starts_with("mm.2.")) name.replace(0, 4, "mm.3");
    w.add_tensor(name, t.ne, t.type, src->tensor_data(t));
  }
  const std::vector<float> ones(128, 1.0f), zeros(128, 0.0f);
  auto bytes = [](const std::vector<float>& v) { return std::as_bytes(std::span<const float>(v)); };
  w.add_tensor("mm.1.weight", {128}, DType::F32, bytes(ones));
  w.add_tensor("mm.1.bias", {128}, DType::F32, bytes(zeros));
  if (with_last_norm) {
    w.add_tensor("mm.4.weight", {128}, DType::F32, bytes(ones));
    w.add_tensor("mm.4.bias", {128}, DType::F32, bytes(zeros));
  }
  return w.to_bytes();
}

TEST(ClipProjectorMlpNorm, EndsWithALayerNorm) {
  NAVEE_REQUIRE_SHARED(kFixture);
  const auto file = mlp_norm_file(true);
  const auto m = ClipVisionModel::from_reader(gguf::Reader::from_bytes(file, "mlp_norm.gguf"));
  EXPECT_EQ(m->hparams().projector, ClipProjector::MlpNorm);
  ThreadPool pool(2);
  std::vector<float> pixels(static_cast<size_t>(m->tile_floats()));
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<float>(i % 97) / 48.0f - 1.0f;
  const auto out = m->encode(pixels, 1, pool);
  ASSERT_EQ(out.size(), static_cast<size_t>(576 * 128));
  for (int64_t r = 0; r < 576; r += 37) {
    double sum = 0, sq = 0;
    for (int64_t i = 0; i < 128; ++i) sum += out[static_cast<size_t>(r * 128 + i)];
    for (int64_t i = 0; i < 128; ++i) sq += std::pow(out[static_cast<size_t>(r * 128 + i)] - sum / 128, 2);
    EXPECT_NEAR(sum / 128, 0.0, 1e-5) << "row " << r;
    EXPECT_NEAR(sq / 128, 1.0, 1e-3) << "row " << r;
  }
}

TEST(ClipProjectorMlpNorm, MissingNormTensorIsNamed) {
  NAVEE_REQUIRE_SHARED(kFixture);
  const auto file = mlp_norm_file(false);
  try {
    ClipVisionModel::from_reader(gguf::Reader::from_bytes(file, "mlp_norm.gguf"));
    ADD_FAILURE() << "loaded without mm.4";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'mm.4.weight' is missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navee
