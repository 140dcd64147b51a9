#pragma once
// A camera frame's pixels, wherever they are: a JPEG/PNG file or an in-memory ROS camera message.

#include <navee/core/image.hpp>
#include <navee/runtime/frame_result.hpp>

namespace navee::runtime {

// Throws navee::Error naming the frame's image (path or message name) when it cannot be decoded.
ImageRGB8 decode_frame_image(const CameraFrame& frame);

}  // namespace navee::runtime
