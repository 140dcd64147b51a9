// The normalisation constants an mmproj file carries (the legacy converter copies them from the HF
// image processor's config): clip.vision.image_mean and clip.vision.image_std, 3 floats each.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/image_preprocess.hpp>

#include <array>
#include <cmath>

namespace navee {
namespace {

void read_triplet(const gguf::Reader& file, const char* key, bool positive, std::array<float, 3>& out) {
  const gguf::Array* arr = file.get_array(key);
  if (arr == nullptr) return;
  if (arr->items.size() != 3)
    fail("{}: {} has {} values, expected 3 (R, G, B)", file.display_name(), key, arr->items.size());
  for (size_t i = 0; i < 3; ++i) {
    const auto v = arr->items[i].as_float();
    if (!v || arr->items[i].as_bool() || !std::isfinite(*v) || (positive && !(*v > 0.0)))
      fail("{}: {}[{}] is {}, expected a finite{} number", file.display_name(), key, i, arr->items[i].to_display(),
           positive ? " positive" : "");
    out[i] = static_cast<float>(*v);
  }
}

}  // namespace

ImageNormalization image_normalization_from_gguf(const gguf::Reader& file) {
  ImageNormalization norm;
  read_triplet(file, "clip.vision.image_mean", false, norm.mean);
  read_triplet(file, "clip.vision.image_std", true, norm.std);
  return norm;
}

}  // namespace navee
