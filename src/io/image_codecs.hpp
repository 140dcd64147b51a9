#pragma once
// Internal to io/: the per-format decoders behind decode_image_bytes, and the checks they share.

#include <navee/core/image.hpp>
#include <navee/io/image_decode.hpp>

#include <cstdint>
#include <span>
#include <string_view>

namespace navee::image_detail {

// The magic bytes were checked by the caller; these decode the rest (or throw navee::Error naming `name`).
ImageRGB8 decode_jpeg(std::span<const uint8_t> bytes, std::string_view name, const ImageLimits& limits);
ImageRGB8 decode_png(std::span<const uint8_t> bytes, std::string_view name, const ImageLimits& limits);

// Throws before anything is allocated when the header's dimensions are zero, do not fit ImageRGB8's int
// fields, or exceed limits.max_pixels.
void check_image_dimensions(uint64_t width, uint64_t height, std::string_view name, std::string_view format,
                            const ImageLimits& limits);

}  // namespace navee::image_detail
