#include <navee/core/error.hpp>
#include <navee/ee/crop.hpp>

#include <algorithm>
#include <cmath>

namespace navee {

PixelRect task_crop_rect(const TaskDefinition& task, const std::optional<BoundingBox>& box, int image_width,
                         int image_height) {
  if (task.crop.mode == CropPolicy::Mode::Frame) return {0, 0, image_width, image_height};
  if (!box) fail("task '{}' crops to the object's box, but the record has no box", task.id);
  double x0 = box->x - task.crop.margin * box->width, x1 = box->x + box->width * (1 + task.crop.margin);
  double y0 = box->y - task.crop.margin * box->height, y1 = box->y + box->height * (1 + task.crop.margin);
  // Grow small crops around their centre: a 12-pixel traffic light upsampled alone to 336 pixels carries
  // nothing but blur, its housing and surroundings do.
  const double min_size = task.crop.min_size;
  if (x1 - x0 < min_size) {
    const double c = 0.5 * (x0 + x1);
    x0 = c - 0.5 * min_size, x1 = c + 0.5 * min_size;
  }
  if (y1 - y0 < min_size) {
    const double c = 0.5 * (y0 + y1);
    y0 = c - 0.5 * min_size, y1 = c + 0.5 * min_size;
  }
  const int ix0 = std::clamp(static_cast<int>(std::floor(x0)), 0, image_width);
  const int iy0 = std::clamp(static_cast<int>(std::floor(y0)), 0, image_height);
  const int ix1 = std::clamp(static_cast<int>(std::ceil(x1)), 0, image_width);
  const int iy1 = std::clamp(static_cast<int>(std::ceil(y1)), 0, image_height);
  if (ix1 <= ix0 || iy1 <= iy0)
    fail("task '{}': box [{}, {}, {}, {}] lies outside the {}x{} image", task.id, box->x, box->y, box->width,
         box->height, image_width, image_height);
  return {ix0, iy0, ix1 - ix0, iy1 - iy0};
}

ImageRGB8 crop_to_rect(const ImageRGB8& image, const PixelRect& r) {
  if (r == PixelRect{0, 0, image.width, image.height}) return image;
  return crop_image(image, r.x, r.y, r.width, r.height);
}

ImageRGB8 crop_for_task(const TaskDefinition& task, const std::optional<BoundingBox>& box, const ImageRGB8& image) {
  return crop_to_rect(image, task_crop_rect(task, box, image.width, image.height));
}

}  // namespace navee
