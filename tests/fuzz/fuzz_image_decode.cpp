// libFuzzer target: any bytes as an image file (JPEG, PNG or neither). The decoder may refuse them with
// navee::Error but must never crash, leak, hang or read out of bounds. Small limits keep a header that
// claims a huge image from turning each run into a large allocation, as the real limits do at scale.

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include <cstddef>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const navee::ImageLimits limits{.max_pixels = 4'000'000, .max_file_bytes = 8u << 20};
  try {
    const navee::ImageRGB8 image =
        navee::decode_image_bytes(std::as_bytes(std::span(data, size)), "<fuzz>", limits);
    // A decoded image must be exactly as large as it says: touching the last byte lets ASan check it.
    if (image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3 ||
        image.pixels.empty())
      __builtin_trap();
    volatile uint8_t last = image.pixels.back();
    (void)last;
  } catch (const navee::Error&) {
  }
  return 0;
}
