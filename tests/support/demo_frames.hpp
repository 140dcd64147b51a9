#pragma once
// Pixel checks of the demo generators' frames (tools/demo_scene.hpp draws them for navee-demo-scenes and
// navee-demo-drive alike): whether a light's box shows what its label says, measured the way it is drawn.

#include <navee/core/image.hpp>
#include <navee/io/manifest.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace navee::test {

// Mean colour of a ring inside lamp k of a housing (three lamps, as the generator draws them: stacked,
// red on top, in a tall box; side by side, red on the left, in a wide one): the ring avoids the lit
// lamp's whitish core and the housing around the lamp.
inline std::array<double, 3> lamp_colour(const ImageRGB8& image, const BoundingBox& box, int k) {
  const bool horizontal = box.width > box.height;
  const double across = horizontal ? box.height : box.width;
  const double cx = horizontal ? box.x + box.width * (k + 0.5) / 3.0 : box.x + box.width / 2.0;
  const double cy = horizontal ? box.y + box.height / 2.0 : box.y + box.height * (k + 0.5) / 3.0;
  const double r = across * 0.34;
  std::array<double, 3> sum{};
  int n = 0;
  for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r); ++y)
    for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r); ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (d < 0.55 * r || d > 0.85 * r || x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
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

// Whether the lamps of a housing show `label` (red | yellow | green | off): the lit lamp bright and of its
// colour, the others dark; "" when they do, else what is wrong. Far lights (a lamp ring of a few
// pixels) are measured all the same: the generator draws them at 8 px across and more.
inline std::string lamps_show(const ImageRGB8& image, const BoundingBox& b, const std::string& label) {
  static const char* kOrder[] = {"red", "yellow", "green"};
  for (int k = 0; k < 3; ++k) {
    const auto c = lamp_colour(image, b, k);
    const bool lit = label == kOrder[k];
    const std::string what = std::string("lamp ") + kOrder[k] + " (" + std::to_string(static_cast<int>(c[0])) + "," +
                             std::to_string(static_cast<int>(c[1])) + "," + std::to_string(static_cast<int>(c[2])) + ")";
    const bool colour_fits = k == 0   ? c[0] > 2 * c[1]
                             : k == 1 ? c[0] > 1.5 * c[2] && c[1] > 1.5 * c[2]
                                      : c[1] > 1.5 * c[0];
    if (!lit) {
      // Dark means not showing its own colour: the lit neighbour's glow may tint an unlit lamp's ring
      // (a near light in the drive: (117,53,47) red on the green lamp under red), which is not a wrong label.
      if (brightest_channel(c) >= 110 && colour_fits) return what + " should be dark under " + label;
      continue;
    }
    if (brightest_channel(c) <= 180) return what + " should be lit";
    if (!colour_fits) return what + " is not " + label;
  }
  return "";
}

}  // namespace navee::test
