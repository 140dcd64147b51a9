#pragma once
// Image preprocessing for CLIP-based vision encoders, reproducing what the reference processors do in
// Python, because the model was trained on their pixels: PIL's bicubic resize (HF transformers resizes
// uint8 images through PIL), HF CLIPImageProcessor's shortest-edge resize and centre crop, original
// LLaVA's "pad to a square with the mean colour", and the final rescale + normalise to float CHW.
// Pure computation on ImageRGB8; decoding files is io/'s job.

#include <navee/core/image.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

// PIL's Image.resize((width, height), Image.BICUBIC) for an RGB image, to the byte: a separable
// convolution with the a = -0.5 cubic kernel, the kernel widened by the scale factor when shrinking
// (antialiasing), coefficients normalised to sum 1 and then fixed to 22-bit integers, horizontal pass
// first into an 8-bit intermediate, then the vertical pass, both rounded and clipped to 0..255.
// Same size returns a copy. Throws navee::Error for an empty or inconsistent source or a target size
// outside 1..65535 per side or above 100 M pixels.
ImageRGB8 resize_bicubic_pil(const ImageRGB8& src, int width, int height);

// The rectangle [x, x + width) x [y, y + height), which must lie inside the image (throws otherwise).
ImageRGB8 crop(const ImageRGB8& src, int x, int y, int width, int height);

// A width x height canvas filled with `fill`, with `src` pasted at (x, y); whatever of `src` falls
// outside the canvas is dropped (like PIL's Image.paste).
ImageRGB8 paste_on_canvas(const ImageRGB8& src, int width, int height, int x, int y, std::array<uint8_t, 3> fill);

// HF get_resize_output_image_size(default_to_square=False): the short side becomes `shortest_edge`, the
// long side int(shortest_edge * long / short) (truncated, as Python's int() does).
struct ImageSize {
  int width = 0;
  int height = 0;
};
ImageSize shortest_edge_size(int width, int height, int shortest_edge);

// HF CLIPImageProcessor without the float steps: resize so the short side is `shortest_edge` (PIL
// bicubic), then the centred crop_size x crop_size window, its top-left corner at ((w - crop) // 2,
// (h - crop) // 2).
ImageRGB8 clip_resize_and_center_crop(const ImageRGB8& src, int shortest_edge, int crop_size);

// Original LLaVA's expand2square: the image centred on a square canvas of its longer side, the offset
// (long - short) // 2, the rest filled with `fill`. A square image is returned unchanged.
ImageRGB8 expand_to_square(const ImageRGB8& src, std::array<uint8_t, 3> fill);

// CLIP's per-channel normalisation. Defaults are OpenAI CLIP's (what HF's CLIPImageProcessor uses);
// an mmproj file stores its own in clip.vision.image_mean / image_std.
struct ImageNormalization {
  std::array<float, 3> mean{0.48145466f, 0.4578275f, 0.40821073f};
  std::array<float, 3> std{0.26862954f, 0.26130258f, 0.27577711f};
};

// clip.vision.image_mean / image_std of an mmproj file; OpenAI CLIP's values for a key that is absent.
// Throws navee::Error naming the file and key for an array that is not 3 numbers, or a std that is not a
// positive finite number.
ImageNormalization image_normalization_from_gguf(const gguf::Reader& file);

// The colour original LLaVA pads with: tuple(int(x * 255) for x in image_mean), truncated.
std::array<uint8_t, 3> mean_fill_color(const ImageNormalization& norm);

// How a LLaVA-1.5 image becomes its single tile.
enum class Llava15Mode {
  kCenterCrop,   // HF LlavaProcessor / CLIPImageProcessor: shortest edge to the tile size, centre crop
  kPadToSquare,  // original LLaVA (image_aspect_ratio="pad"): expand2square with the mean colour, then
                 // the same CLIP processing (now a plain resize to tile x tile)
};
ImageRGB8 preprocess_llava15(const ImageRGB8& src, int tile_size, Llava15Mode mode, const ImageNormalization& norm);

// The CLIP input: float [3][height][width], channels first as the patch convolution reads it,
// value (pixel / 255 - mean[c]) / std[c] computed the way HF does it (rescale in double, then float).
// std must be non-zero (throws otherwise). `out` must hold exactly 3 * width * height floats.
void normalize_to_chw(const ImageRGB8& src, const ImageNormalization& norm, std::span<float> out);
std::vector<float> normalize_to_chw(const ImageRGB8& src, const ImageNormalization& norm);

}  // namespace navee
