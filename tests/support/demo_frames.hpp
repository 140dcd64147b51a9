#pragma once
// Pixel checks of the demo generators' frames (tools/demo_scene.hpp draws them for navee-demo-scenes and
// navee-demo-drive alike): whether a box holds what its label says, measured the way the scenes are drawn.

#include <navee/core/image.hpp>
#include <navee/io/manifest.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace navee::test {

// Mean colour of a ring inside lamp k of a housing (three lamps stacked, as the generator draws them):
// the ring avoids the lit lamp's whitish core and the housing around the lamp.
inline std::array<double, 3> lamp_colour(const ImageRGB8& image, const BoundingBox& box, int k) {
  const double cx = box.x + box.width / 2.0, cy = box.y + box.height * (k + 0.5) / 3.0, r = box.width * 0.34;
  std::array<double, 3> sum{};
  int n = 0;
  for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r); ++y)
    for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r); ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (d < 0.55 * r || d > 0.85 * r) continue;
      const uint8_t* p = image.at(x, y);
      for (int c = 0; c < 3; ++c) sum[static_cast<size_t>(c)] += p[c];
      ++n;
    }
  for (double& s : sum) s /= std::max(n, 1);
  return sum;
}

inline double brightest_channel(const std::array<double, 3>& c) { return std::max({c[0], c[1], c[2]}); }

// The share of the box's pixels (those inside the image) for which `match` holds.
template <typename Match>
double share_of_pixels(const ImageRGB8& image, const BoundingBox& b, Match match) {
  int hits = 0, n = 0;
  for (int y = static_cast<int>(b.y); y < static_cast<int>(b.y + b.height); ++y)
    for (int x = static_cast<int>(b.x); x < static_cast<int>(b.x + b.width); ++x) {
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      hits += match(image.at(x, y)) ? 1 : 0;
      ++n;
    }
  return n == 0 ? 0.0 : static_cast<double>(hits) / n;
}

// The share of a pedestrian box's pixels in what its label puts there: a person's dark blue coat, or for
// "no" the traffic cone's orange.
inline double pedestrian_share(const ImageRGB8& image, const BoundingBox& b, bool person) {
  return share_of_pixels(image, b, [&](const uint8_t* p) {
    return person ? std::abs(p[0] - 48) < 10 && std::abs(p[1] - 52) < 10 && std::abs(p[2] - 72) < 10
                  : p[0] > 200 && p[1] > 80 && p[1] < 140 && p[2] < 70;
  });
}

}  // namespace navee::test
