#pragma once
// Which pixels a task looks at: the whole frame, or an object's box grown by the task's margin (context
// around the object helps a VLM, as the crop-then-ask protocols of CODA-style evaluations do) and to the
// task's minimum size, clamped to the image.

#include <navee/core/image.hpp>
#include <navee/ee/task.hpp>
#include <navee/io/manifest.hpp>

#include <optional>
#include <string>

namespace navee {

struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const PixelRect&) const = default;
};

// Throws (naming the task) when the task crops to a box and none is given, or when the box lies
// entirely outside the image.
PixelRect task_crop_rect(const TaskDefinition& task, const std::optional<BoundingBox>& box, int image_width,
                         int image_height);

// The rect's pixels (the image itself when the rect is the whole frame).
ImageRGB8 crop_to_rect(const ImageRGB8& image, const PixelRect& rect);
ImageRGB8 crop_for_task(const TaskDefinition& task, const std::optional<BoundingBox>& box, const ImageRGB8& image);

}  // namespace navee
