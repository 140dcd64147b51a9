#include <navee/io/image_decode.hpp>
#include <navee/runtime/frame_image.hpp>

namespace navee::runtime {

ImageRGB8 decode_frame_image(const CameraFrame& frame) {
  if (!frame.memory) return decode_image_file(frame.image);
  const InMemoryImage& m = *frame.memory;
  const std::string name = frame.image.string();
  if (m.raw_encoding.empty()) return decode_image_bytes(std::as_bytes(std::span(m.bytes)), name);
  return decode_raw_image({m.raw_encoding, m.width, m.height, m.step, m.big_endian, m.bytes}, name);
}

}  // namespace navee::runtime
