// Rendering of the demo's synthetic driving frames (see demo_scene.hpp): the background (sky, skyline,
// ground, lanes, zebra), the traffic lights, the objects (demo_objects.cpp), then the camera (rain, blur,
// sensor noise).

#include "demo_canvas.hpp"
#include "demo_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace navee::demo {

using draw::Canvas;
using draw::Rgb;
using draw::Shade;

namespace {

uint64_t mix_bits(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The light of the scene: daylight white, dusk orange and dim, night dark blue with the car's own
// headlights lighting what is near (Shade adds that per distance through the ambient it returns).
struct SceneLight {
  Shade shade;
  Rgb sky_top, sky_low;
  float headlights = 0;  // extra light on near things at night (0 .. 1 of the day's)
};

SceneLight scene_light(const Conditions& c) {
  SceneLight l;
  const float k = static_cast<float>(c.brightness);
  switch (c.lighting) {
    case Lighting::Day:
      l.shade.ambient = {k, k, k};
      l.sky_top = draw::scale({80, 130, 195}, k);
      l.sky_low = draw::scale({190, 205, 222}, k);
      break;
    case Lighting::Dusk:
      l.shade.ambient = draw::scale({0.78f, 0.62f, 0.52f}, k);
      l.sky_top = draw::scale({70, 60, 110}, k);
      l.sky_low = draw::scale({235, 140, 80}, k);
      break;
    case Lighting::Night:
      l.shade.ambient = draw::scale({0.30f, 0.32f, 0.42f}, k);
      l.sky_top = draw::scale({8, 10, 24}, k);
      l.sky_low = draw::scale({28, 32, 52}, k);
      l.headlights = 0.55f;
      break;
  }
  if (c.weather == Weather::Rain) {
    l.shade.ambient = draw::scale(l.shade.ambient, 0.8f);
    l.sky_top = draw::mix(l.sky_top, draw::scale({120, 122, 128}, l.shade.ambient.g), 0.7f);
    l.sky_low = draw::mix(l.sky_low, draw::scale({150, 152, 158}, l.shade.ambient.g), 0.7f);
  }
  if (c.weather == Weather::Fog) {
    l.shade.fog = static_cast<float>(std::clamp(c.fog, 0.0, 0.95));
    l.shade.fog_colour = draw::scale({196, 198, 202}, (l.shade.ambient.r + l.shade.ambient.g + l.shade.ambient.b) / 3);
  }
  return l;
}

// The shade of things at distance `far`: the scene's, with headlights on near things at night.
Shade shade_at(const SceneLight& l, float far) {
  Shade s = l.shade;
  const float near = 1.0f - std::clamp(far, 0.0f, 1.0f);
  const float lift = l.headlights * near * near;
  s.ambient = {s.ambient.r + lift, s.ambient.g + lift, s.ambient.b + lift * 0.9f};
  return s;
}

void draw_sky(Canvas& c, const Scene& s, const SceneLight& l) {
  for (int y = 0; y < s.horizon; ++y) {
    const Rgb row = l.shade.fogged(draw::mix(l.sky_top, l.sky_low, static_cast<float>(y) / s.horizon), 1.0f);
    std::fill(c.row(y), c.row(y) + c.width(), row);
  }
}

// Buildings and trees along the horizon, left and right of the road; lit windows at night.
void draw_skyline(Canvas& c, const Scene& s, const SceneLight& l) {
  Rng rng(s.texture_seed ^ 0x5ca1ab1eull);
  const float fog_far = 0.9f;
  const double k = s.width / 640.0;
  for (int x = 0; x < c.width();) {
    const int w = static_cast<int>(rng.between(18, 70) * k);
    const int h = rng.between(8, 55);
    const bool tree = rng.chance(0.35);
    const Rgb material = tree ? Rgb{60, 95, 60} : draw::mix({120, 125, 140}, {165, 160, 150}, static_cast<float>(rng.uniform()));
    if (std::abs(x + w / 2 - s.vanishing_x) > 40 * k) {
      c.fill_rect(x, s.horizon - h, w, h, l.shade.surface(material, fog_far));
      if (!tree && s.conditions.lighting == Lighting::Night)
        for (int wy = s.horizon - h + 3; wy < s.horizon - 3; wy += 6)
          for (int wx = x + 3; wx < x + w - 3; wx += 7)
            if (rng.chance(0.3)) c.fill_rect(wx, wy, 3, 3, l.shade.emissive({230, 200, 120}, fog_far));
    }
    x += w + rng.between(0, 12);
  }
}

void draw_ground(Canvas& c, const Scene& s, const SceneLight& l) {
  const int span = c.height() - s.horizon;
  const float wk = static_cast<float>(s.width) / 640.0f;
  const Rgb verge_far = {120, 135, 100}, verge_near = {75, 105, 60};
  const Rgb road_far = {125, 125, 130}, road_near = {72, 72, 78};
  const Rgb paint = {235, 235, 225};
  const int zebra_far = s.crosswalk_y < 0 ? -1 : s.crosswalk_y - std::max(3, (s.crosswalk_y - s.horizon) / 5);
  for (int y = s.horizon; y < c.height(); ++y) {
    const float t = (y - s.horizon + 0.5f) / span;  // 0 at the horizon, 1 at the bottom row
    const Shade shade = shade_at(l, 1.0f - t);
    const float half = (4 + t * 420) * wk;            // road half-width in pixels at this row
    const float edge = 0.86f * half, edge_width = 0.6f + t * 6;
    const float centre_width = 0.6f + t * 7;
    // Distance along the road grows as 1/t: dashes shrink and crowd towards the horizon.
    const double depth = 1.0 / (t + 0.02);
    const bool dash = std::fmod(depth * 0.9 + s.dash_phase, 1.0) < 0.45;
    const bool zebra = s.crosswalk_y >= 0 && y > zebra_far && y <= s.crosswalk_y;
    const Rgb verge = shade.surface(draw::mix(verge_far, verge_near, t), 1.0f - t);
    const Rgb road = shade.surface(draw::mix(road_far, road_near, t), 1.0f - t);
    const Rgb line = shade.surface(paint, 1.0f - t);
    Rgb* row = c.row(y);
    // Spans of columns rather than a test per pixel: verge, road, then the paint over the road.
    const float cx = static_cast<float>(s.vanishing_x);
    const auto fill = [&](float x0, float x1, Rgb colour) {  // pixels whose centre lies in [x0, x1)
      const int a = std::clamp(static_cast<int>(std::ceil(x0 - 0.5f)), 0, c.width());
      const int b = std::clamp(static_cast<int>(std::ceil(x1 - 0.5f)), 0, c.width());
      if (b > a) std::fill(row + a, row + b, colour);
    };
    std::fill(row, row + c.width(), verge);
    fill(cx - half, cx + half, road);
    for (const float side : {-1.0f, 1.0f}) fill(cx + side * edge - edge_width / 2, cx + side * edge + edge_width / 2, line);
    if (dash) fill(cx - centre_width / 2, cx + centre_width / 2, line);
    if (zebra) {
      // Zebra stripes across the road, along the direction of travel, symmetric about the lane's centre.
      const float stripe = std::max(2.0f, half / 9.0f);
      for (float x0 = -edge; x0 < edge; x0 += 2 * stripe) fill(cx + x0, cx + std::min(edge, x0 + stripe), line);
    }
  }
}

Rgb lamp_colour(LampState s, bool lit) {
  static constexpr std::array<Rgb, 3> kLit = {{{235, 45, 35}, {250, 195, 40}, {45, 225, 115}}};
  static constexpr std::array<Rgb, 3> kDark = {{{72, 34, 30}, {72, 62, 30}, {30, 62, 44}}};
  const auto i = static_cast<size_t>(s);
  return lit ? kLit[i] : kDark[i];
}

void draw_light(Canvas& c, const Scene& s, const SceneLight& l, const TrafficLight& light) {
  const Rect& b = light.housing;
  const Shade shade = shade_at(l, light.far);
  const Rgb metal = shade.surface({58, 60, 62}, light.far);
  const int across = light.horizontal ? b.height : b.width;  // the housing's short side
  const int pole = std::max(2, across / 6);
  if (light.horizontal) {
    // A mast arm from the nearer side of the frame, on a pole there (hanging) or a short pole below.
    if (light.hanging) {
      const bool from_left = b.x + b.width / 2 < s.width / 2;
      const int arm_y = b.y + b.height / 2 - pole / 2;
      if (from_left) c.fill_rect(0, arm_y, b.x, pole, metal);
      else c.fill_rect(b.x + b.width, arm_y, s.width - b.x - b.width, pole, metal);
    } else {
      const int ground = s.horizon + 26 + across;
      c.fill_rect(b.x + b.width / 2 - pole / 2, b.y + b.height, pole, ground - b.y - b.height, metal);
    }
  } else if (light.hanging) {
    c.fill_rect(b.x + b.width / 2 - 1, 0, 2, b.y, shade.surface({40, 40, 42}, light.far));
  } else {
    const int ground = s.horizon + (b.x + b.width / 2 < s.vanishing_x ? 30 : 26) + b.width;
    c.fill_rect(b.x + b.width / 2 - pole / 2, b.y + b.height, pole, ground - b.y - b.height, metal);
  }
  // Housing: a dark box with a slightly lighter rim (dark at any light: it is painted black).
  c.fill_rect(b.x, b.y, b.width, b.height, shade.fogged({46, 48, 50}, light.far));
  c.fill_rect(b.x + 1, b.y + 1, b.width - 2, b.height - 2, shade.fogged({24, 25, 27}, light.far));
  const double radius = across * 0.34;
  for (int k = 0; k < 3; ++k) {
    const auto lamp = static_cast<LampState>(k);
    const bool lit = light.state == lamp;
    const double cx = light.horizontal ? b.x + b.width * (k + 0.5) / 3.0 : b.x + b.width / 2.0;
    const double cy = light.horizontal ? b.y + b.height / 2.0 : b.y + b.height * (k + 0.5) / 3.0;
    const Rgb colour = shade.fogged(lamp_colour(lamp, lit), light.far);
    c.disc(static_cast<float>(cx), static_cast<float>(cy), static_cast<float>(radius), colour);
    if (!lit) continue;
    // Glow: a soft halo around the lit lamp and a bright core, as a camera sees a lamp.
    // The halo stays within a pixel or two of the housing, so that the labelled box holds the light.
    constexpr double kHalo = 1.6;
    for (int y = static_cast<int>(cy - kHalo * radius); y <= static_cast<int>(cy + kHalo * radius); ++y)
      for (int x = static_cast<int>(cx - kHalo * radius); x <= static_cast<int>(cx + kHalo * radius); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy) / radius;
        if (d > 1.0 && d < kHalo) c.add(x, y, colour, static_cast<float>(0.5 * (kHalo - d) * (kHalo - d)));
      }
    c.disc(static_cast<float>(cx), static_cast<float>(cy), static_cast<float>(radius * 0.45),
           draw::mix(colour, {255, 255, 240}, 0.55f));
  }
}

// Slanted, pale streaks over everything, as rain looks at a short exposure.
void draw_rain(Canvas& c, const Scene& s) {
  Rng rng(s.texture_seed ^ 0x7a1b0ull);
  const int n = c.width() * c.height() / 500;
  const float slant = static_cast<float>(0.15 + 0.2 * rng.uniform());
  const Rgb streak = {200, 205, 215};
  for (int i = 0; i < n; ++i) {
    const int x0 = rng.between(0, c.width() - 1), y0 = rng.between(0, c.height() - 1), len = rng.between(6, 18);
    const float alpha = static_cast<float>(0.15 + 0.2 * rng.uniform());
    for (int k = 0; k < len; ++k) c.blend(x0 + static_cast<int>(std::lround(slant * k)), y0 + k, streak, alpha);
  }
}

// A [1 2 1] / 4 blur in x, then in y, a row at a time (cache-friendly).
void blur3(Canvas& c) {
  const int w = c.width(), h = c.height();
  const auto tap = [](Rgb a, Rgb m, Rgb b) {
    return Rgb{(a.r + 2 * m.r + b.r) * 0.25f, (a.g + 2 * m.g + b.g) * 0.25f, (a.b + 2 * m.b + b.b) * 0.25f};
  };
  std::vector<Rgb> copy(static_cast<size_t>(w));
  for (int y = 0; y < h; ++y) {
    Rgb* row = c.row(y);
    std::copy(row, row + w, copy.begin());
    for (int x = 0; x < w; ++x)
      row[x] = tap(copy[static_cast<size_t>(std::max(0, x - 1))], copy[static_cast<size_t>(x)],
                   copy[static_cast<size_t>(std::min(w - 1, x + 1))]);
  }
  std::vector<Rgb> above(c.row(0), c.row(0) + w), here(static_cast<size_t>(w));
  for (int y = 0; y < h; ++y) {
    Rgb* row = c.row(y);
    std::copy(row, row + w, here.begin());
    const Rgb* below = c.row(std::min(h - 1, y + 1));
    for (int x = 0; x < w; ++x)
      row[x] = tap(above[static_cast<size_t>(x)], here[static_cast<size_t>(x)], below[x]);
    std::swap(above, here);
  }
}

// Sensor noise: a fixed value in [-1, 1) per pixel (four pixels per 64-bit hash), times the amplitude.
ImageRGB8 to_rgb8(Canvas& c, uint64_t noise_seed, double amplitude) {
  ImageRGB8 image(c.width(), c.height());
  const auto a = static_cast<float>(amplitude);
  std::vector<float> noise(static_cast<size_t>(c.width()));
  for (int y = 0; y < c.height(); ++y) {
    for (int x = 0; x < c.width(); x += 4) {
      uint64_t bits = mix_bits(noise_seed ^ (static_cast<uint64_t>(y) << 32 | static_cast<uint32_t>(x)));
      for (int k = x; k < std::min(x + 4, c.width()); ++k, bits >>= 16)
        noise[static_cast<size_t>(k)] = a * (static_cast<float>(bits & 0xffff) * (2.0f / 65536.0f) - 1.0f);
    }
    const Rgb* row = c.row(y);
    uint8_t* out = image.at(0, y);
    // Rounded half up (the values are clamped non-negative first): lround is a libm call per channel.
    for (int x = 0; x < c.width(); ++x, out += 3) {
      const float n = noise[static_cast<size_t>(x)];
      out[0] = static_cast<uint8_t>(std::clamp(row[x].r + n, 0.0f, 255.0f) + 0.5f);
      out[1] = static_cast<uint8_t>(std::clamp(row[x].g + n, 0.0f, 255.0f) + 0.5f);
      out[2] = static_cast<uint8_t>(std::clamp(row[x].b + n, 0.0f, 255.0f) + 0.5f);
    }
  }
  return image;
}

}  // namespace

uint64_t Rng::next() { return mix_bits(state_ += 0x9E3779B97F4A7C15ull); }
double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
int Rng::between(int lo, int hi) {
  return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1));
}

bool operator==(const Rect& a, const Rect& b) {
  return a.x == b.x && a.y == b.y && a.width == b.width && a.height == b.height;
}

std::string_view lamp_label(LampState s) {
  switch (s) {
    case LampState::Red: return "red";
    case LampState::Yellow: return "yellow";
    case LampState::Green: return "green";
    case LampState::Off: return "off";
  }
  return "off";
}

Category category_of(ObjectKind k) {
  switch (k) {
    case ObjectKind::Pedestrian: return Category::Pedestrian;
    case ObjectKind::Cyclist: return Category::Cyclist;
    case ObjectKind::Car:
    case ObjectKind::Truck:
    case ObjectKind::Bus: return Category::Vehicle;
    case ObjectKind::Dog:
    case ObjectKind::Deer:
    case ObjectKind::Cow: return Category::Animal;
    case ObjectKind::Cone:
    case ObjectKind::Bin:
    case ObjectKind::Barrier: return Category::Other;
  }
  return Category::Other;
}

std::string_view kind_name(ObjectKind k) {
  static constexpr std::array<std::string_view, 11> kNames = {"pedestrian", "cyclist", "car",  "truck", "bus",    "dog",
                                                             "deer",       "cow",     "cone", "bin",   "barrier"};
  return kNames[static_cast<size_t>(k)];
}

std::string_view category_task(Category c) {
  switch (c) {
    case Category::Pedestrian: return "pedestrian";
    case Category::Cyclist: return "cyclist";
    case Category::Vehicle: return "vehicle";
    case Category::Animal: return "animal";
    case Category::Other: return "";
  }
  return "";
}

std::string_view lighting_name(Lighting l) {
  return l == Lighting::Day ? "day" : l == Lighting::Dusk ? "dusk" : "night";
}
std::string_view weather_name(Weather w) { return w == Weather::Clear ? "clear" : w == Weather::Rain ? "rain" : "fog"; }

ObjectSize object_size(ObjectKind k, View v) {
  const bool rear = v == View::Rear;
  switch (k) {
    case ObjectKind::Pedestrian: return {0.62, 1.75};
    case ObjectKind::Cyclist: return {1.75, 1.8};
    case ObjectKind::Car: return rear ? ObjectSize{1.8, 1.5} : ObjectSize{4.4, 1.5};
    case ObjectKind::Truck: return rear ? ObjectSize{2.5, 3.3} : ObjectSize{7.5, 3.3};
    case ObjectKind::Bus: return rear ? ObjectSize{2.55, 3.2} : ObjectSize{11.0, 3.2};
    case ObjectKind::Dog: return {1.0, 0.75};
    case ObjectKind::Deer: return {1.6, 1.7};
    case ObjectKind::Cow: return {2.3, 1.5};
    case ObjectKind::Cone: return {0.54, 0.75};
    case ObjectKind::Bin: return {0.6, 1.05};
    case ObjectKind::Barrier: return {2.2, 1.0};
  }
  return {1.0, 1.0};
}

double ground_px_per_m(const Scene& s, double t) { return 420.0 / 5.0 * t * s.width / 640.0; }
double ground_t(const Scene& s, int y) {
  return std::clamp((y - s.horizon + 0.5) / std::max(1, s.height - s.horizon), 0.0, 1.0);
}

ImageRGB8 render_scene(const Scene& s) {
  Canvas c(s.width, s.height);
  const SceneLight light = scene_light(s.conditions);
  draw_sky(c, s, light);
  draw_skyline(c, s, light);
  draw_ground(c, s, light);
  for (const TrafficLight& l : s.lights) draw_light(c, s, light, l);
  for (const SceneObject& o : s.objects) {
    const Shade shade = shade_at(light, o.far);
    draw::draw_object(c, shade, o);
    draw::draw_occluder(c, shade, o);
  }
  if (s.conditions.weather == Weather::Rain) draw_rain(c, s);
  if (s.conditions.blur) blur3(c);
  return to_rgb8(c, s.texture_seed, s.conditions.noise);
}

}  // namespace navee::demo
