// Layout and rendering of the demo's synthetic driving frames (see demo_scene.hpp).

#include "demo_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace navee::demo {
namespace {

struct Rgb {
  double r = 0, g = 0, b = 0;
};

Rgb mix(Rgb a, Rgb b, double t) { return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t}; }
Rgb scale(Rgb c, double k) { return {c.r * k, c.g * k, c.b * k}; }

// Float canvas: blending and glow without clipping until the frame is written out.
class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), px_(static_cast<size_t>(w) * static_cast<size_t>(h)) {}
  int width() const { return w_; }
  int height() const { return h_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w_ && y < h_; }
  Rgb& at(int x, int y) { return px_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)]; }
  void blend(int x, int y, Rgb c, double alpha) {
    if (!inside(x, y) || alpha <= 0) return;
    Rgb& p = at(x, y);
    p = mix(p, c, std::min(alpha, 1.0));
  }
  void add(int x, int y, Rgb c, double k) {
    if (!inside(x, y) || k <= 0) return;
    Rgb& p = at(x, y);
    p = {p.r + c.r * k, p.g + c.g * k, p.b + c.b * k};
  }
  void fill_rect(int x0, int y0, int w, int h, Rgb c) {
    for (int y = std::max(0, y0); y < std::min(h_, y0 + h); ++y)
      for (int x = std::max(0, x0); x < std::min(w_, x0 + w); ++x) at(x, y) = c;
  }
  // A disc with a one-pixel antialiased edge.
  void disc(double cx, double cy, double radius, Rgb c) {
    for (int y = static_cast<int>(cy - radius - 1); y <= static_cast<int>(cy + radius + 1); ++y)
      for (int x = static_cast<int>(cx - radius - 1); x <= static_cast<int>(cx + radius + 1); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        blend(x, y, c, std::clamp(radius + 0.5 - d, 0.0, 1.0));
      }
  }

 private:
  int w_, h_;
  std::vector<Rgb> px_;
};

uint64_t mix_bits(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A fixed value in [-1, 1) per pixel: sensor-like noise, so that no region is perfectly flat.
double pixel_noise(uint64_t seed, int x, int y) {
  const uint64_t h = mix_bits(seed ^ (static_cast<uint64_t>(y) << 32 | static_cast<uint32_t>(x)));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}

void draw_sky(Canvas& c, const Scene& s) {
  const Rgb top = scale({80, 130, 195}, s.daylight), low = scale({190, 205, 222}, s.daylight);
  for (int y = 0; y < s.horizon; ++y) {
    const Rgb row = mix(top, low, static_cast<double>(y) / s.horizon);
    for (int x = 0; x < c.width(); ++x) c.at(x, y) = row;
  }
}

// Buildings and trees along the horizon, left and right of the road.
void draw_skyline(Canvas& c, const Scene& s) {
  Rng rng(s.texture_seed ^ 0x5ca1ab1eull);
  for (int x = 0; x < c.width();) {
    const int w = rng.between(18, 70);
    const int h = rng.between(8, 55);
    const bool tree = rng.chance(0.35);
    const Rgb colour = tree ? scale({60, 95, 60}, s.daylight) : scale(mix({120, 125, 140}, {165, 160, 150}, rng.uniform()), s.daylight);
    if (std::abs(x + w / 2 - s.vanishing_x) > 40) c.fill_rect(x, s.horizon - h, w, h, colour);
    x += w + rng.between(0, 12);
  }
}

void draw_ground(Canvas& c, const Scene& s) {
  const int span = c.height() - s.horizon;
  const Rgb verge_far = scale({120, 135, 100}, s.daylight), verge_near = scale({75, 105, 60}, s.daylight);
  const Rgb road_far = scale({125, 125, 130}, s.daylight), road_near = scale({72, 72, 78}, s.daylight);
  const Rgb paint = scale({235, 235, 225}, s.daylight);
  for (int y = s.horizon; y < c.height(); ++y) {
    const double t = (y - s.horizon + 0.5) / span;  // 0 at the horizon, 1 at the bottom row
    const double half = 4 + t * 420;                 // road half-width in pixels at this row
    const double edge = 0.86 * half, edge_width = 0.6 + t * 6;
    const double centre_width = 0.6 + t * 7;
    // Distance along the road grows as 1/t: dashes shrink and crowd towards the horizon.
    const double depth = 1.0 / (t + 0.02);
    const bool dash = std::fmod(depth * 0.9 + s.dash_phase, 1.0) < 0.45;
    const Rgb verge = mix(verge_far, verge_near, t), road = mix(road_far, road_near, t);
    for (int x = 0; x < c.width(); ++x) {
      const double dx = std::abs(x + 0.5 - s.vanishing_x);
      Rgb p = dx < half ? road : verge;
      if (std::abs(dx - edge) < edge_width / 2) p = paint;
      if (dash && dx < centre_width / 2) p = paint;
      c.at(x, y) = p;
    }
  }
}

Rgb lamp_colour(LampState s, bool lit) {
  static constexpr std::array<Rgb, 3> kLit = {{{235, 45, 35}, {250, 195, 40}, {45, 225, 115}}};
  static constexpr std::array<Rgb, 3> kDark = {{{72, 34, 30}, {72, 62, 30}, {30, 62, 44}}};
  const auto i = static_cast<size_t>(s);
  return lit ? kLit[i] : kDark[i];
}

void draw_light(Canvas& c, const Scene& s, const TrafficLight& light) {
  const Rect& b = light.housing;
  const Rgb metal = scale({58, 60, 62}, std::min(1.0, s.daylight));
  const int pole = std::max(2, b.width / 6);
  if (light.hanging) {
    c.fill_rect(b.x + b.width / 2 - 1, 0, 2, b.y, scale({40, 40, 42}, 1.0));
  } else {
    const int ground = s.horizon + (b.x + b.width / 2 < s.vanishing_x ? 30 : 26) + b.width;
    c.fill_rect(b.x + b.width / 2 - pole / 2, b.y + b.height, pole, ground - b.y - b.height, metal);
  }
  // Housing: a dark box with a slightly lighter rim.
  c.fill_rect(b.x, b.y, b.width, b.height, {46, 48, 50});
  c.fill_rect(b.x + 1, b.y + 1, b.width - 2, b.height - 2, {24, 25, 27});
  const double radius = b.width * 0.34;
  for (int k = 0; k < 3; ++k) {
    const auto lamp = static_cast<LampState>(k);
    const bool lit = light.state == lamp;
    const double cx = b.x + b.width / 2.0, cy = b.y + b.height * (k + 0.5) / 3.0;
    const Rgb colour = lamp_colour(lamp, lit);
    c.disc(cx, cy, radius, colour);
    if (!lit) continue;
    // Glow: a soft halo around the lit lamp and a bright core, as a camera sees a lamp.
    // The halo stays within a pixel or two of the housing, so that the labelled box holds the light.
    constexpr double kHalo = 1.6;
    for (int y = static_cast<int>(cy - kHalo * radius); y <= static_cast<int>(cy + kHalo * radius); ++y)
      for (int x = static_cast<int>(cx - kHalo * radius); x <= static_cast<int>(cx + kHalo * radius); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy) / radius;
        if (d > 1.0 && d < kHalo) c.add(x, y, colour, 0.5 * (kHalo - d) * (kHalo - d));
      }
    c.disc(cx, cy, radius * 0.45, mix(colour, {255, 255, 240}, 0.55));
  }
}

// The silhouette's parts as fractions of its height, from the feet (x: centre line, y: up from the feet).
constexpr double kHalfWidth = 0.17;  // outer edge of the arms
constexpr double kHeadTop = 1.0;     // top of the hair disc

void draw_cone(Canvas& c, const Cone& cone) {
  const double h = cone.height, x = cone.base_x, y = cone.base_y;
  const Rgb orange = {235, 110, 30}, white = {235, 235, 230}, base = {40, 40, 40};
  for (int py = static_cast<int>(y - h); py < static_cast<int>(y - 0.08 * h); ++py) {
    const double up = (y - py) / h;  // 1 at the tip, 0 at the ground
    const double half = 0.25 * h * (1.0 - up) + 0.03 * h;
    const bool band = up > 0.45 && up < 0.6;
    for (int px = static_cast<int>(std::floor(x - half)); px <= static_cast<int>(std::ceil(x + half)); ++px) {
      const double cover = std::clamp(half + 0.5 - std::abs(px + 0.5 - x), 0.0, 1.0);
      c.blend(px, py, band ? white : orange, cover);
    }
  }
  c.fill_rect(static_cast<int>(std::lround(x - 0.36 * h)), static_cast<int>(std::lround(y - 0.08 * h)),
              static_cast<int>(std::lround(0.72 * h)), std::max(1, static_cast<int>(std::lround(0.08 * h))), base);
}

void draw_pedestrian(Canvas& c, const Pedestrian& p) {
  const double h = p.height, x = p.feet_x, y = p.feet_y;
  const Rgb coat = {48, 52, 72}, trousers = {38, 38, 44}, skin = {150, 110, 90}, hair = {40, 30, 25};
  const auto rect = [&](double x0, double y0, double w, double hh, Rgb col) {
    c.fill_rect(static_cast<int>(std::lround(x0)), static_cast<int>(std::lround(y0)),
                std::max(1, static_cast<int>(std::lround(w))), std::max(1, static_cast<int>(std::lround(hh))), col);
  };
  // Legs, a little apart (walking), then the torso and arms, then the head.
  rect(x - 0.10 * h, y - 0.47 * h, 0.08 * h, 0.47 * h, trousers);
  rect(x + 0.02 * h, y - 0.47 * h, 0.08 * h, 0.47 * h, trousers);
  rect(x - 0.12 * h, y - 0.82 * h, 0.24 * h, 0.38 * h, coat);
  rect(x - 0.17 * h, y - 0.80 * h, 0.05 * h, 0.33 * h, coat);
  rect(x + 0.12 * h, y - 0.80 * h, 0.05 * h, 0.33 * h, coat);
  c.disc(x, y - 0.905 * h, 0.085 * h, skin);
  c.disc(x, y - 0.93 * h, 0.07 * h, hair);
}

ImageRGB8 to_rgb8(Canvas& c, uint64_t noise_seed) {
  ImageRGB8 image(c.width(), c.height());
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) {
      const Rgb p = c.at(x, y);
      const double n = 3.0 * pixel_noise(noise_seed, x, y);
      uint8_t* out = image.at(x, y);
      out[0] = static_cast<uint8_t>(std::clamp(std::lround(p.r + n), 0L, 255L));
      out[1] = static_cast<uint8_t>(std::clamp(std::lround(p.g + n), 0L, 255L));
      out[2] = static_cast<uint8_t>(std::clamp(std::lround(p.b + n), 0L, 255L));
    }
  return image;
}

}  // namespace

uint64_t Rng::next() { return mix_bits(state_ += 0x9E3779B97F4A7C15ull); }
double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
int Rng::between(int lo, int hi) {
  return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1));
}

Rect Pedestrian::box() const {
  // One pixel of slack on each side covers the antialiased edges of the head.
  const int x0 = static_cast<int>(std::floor(feet_x - kHalfWidth * height)) - 1;
  const int x1 = static_cast<int>(std::ceil(feet_x + kHalfWidth * height)) + 1;
  const int y0 = static_cast<int>(std::floor(feet_y - kHeadTop * height)) - 1;
  return {x0, y0, x1 - x0, feet_y + 1 - y0};
}

Rect Cone::box() const {
  const int x0 = static_cast<int>(std::lround(base_x - 0.36 * height));
  const int x1 = x0 + static_cast<int>(std::lround(0.72 * height));
  const int y0 = base_y - height - 1;
  return {x0, y0, x1 - x0, base_y - y0};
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

Scene make_scene(Rng& rng, const std::vector<LampState>& states, bool with_pedestrian) {
  Scene s;
  s.vanishing_x = rng.between(280, 360);
  s.horizon = rng.between(160, 185);
  s.daylight = 0.75 + 0.3 * rng.uniform();
  s.dash_phase = rng.uniform();
  s.texture_seed = rng.next();

  // One light per third of the frame, so that no two overlap; which thirds is random.
  std::array<int, 3> thirds = {0, 1, 2};
  for (int i = 2; i > 0; --i) std::swap(thirds[static_cast<size_t>(i)], thirds[static_cast<size_t>(rng.between(0, i))]);
  const int band = s.width / 3;
  for (size_t i = 0; i < states.size() && i < thirds.size(); ++i) {
    TrafficLight light;
    light.state = states[i];
    const int w = rng.between(14, 30);
    const int h = static_cast<int>(std::lround(w * 2.7));
    const int x0 = thirds[i] * band + 12;
    light.housing = {rng.between(x0, x0 + band - 24 - w), rng.between(24, s.horizon - h - 12), w, h};
    light.hanging = thirds[i] == 1;
    s.lights.push_back(light);
  }
  if (with_pedestrian) {
    Pedestrian p;
    p.feet_y = rng.between(s.horizon + 70, s.height - 12);
    // Nearer (lower) people look taller, as in a real camera.
    p.height = static_cast<int>(std::lround(30 + 0.75 * (p.feet_y - s.horizon) * rng.between(80, 110) / 100.0));
    p.feet_x = rng.between(40, s.width - 40);
    s.pedestrians.push_back(p);
  }
  if (!with_pedestrian || rng.chance(0.3)) {
    Cone cone;
    cone.base_y = rng.between(s.horizon + 50, s.height - 8);
    cone.height = static_cast<int>(std::lround(12 + 0.3 * (cone.base_y - s.horizon)));
    // Away from the pedestrian, when there is one: on the other half of the frame.
    const bool left = with_pedestrian ? s.pedestrians.front().feet_x > s.width / 2 : rng.chance(0.5);
    cone.base_x = left ? rng.between(40, s.width / 2 - 40) : rng.between(s.width / 2 + 40, s.width - 40);
    s.cones.push_back(cone);
  }
  return s;
}

namespace {

// The drive camera, fitted to draw_ground: a ground point Z metres ahead lies on the row whose renderer
// depth 1/(t + 0.02) is Z / kNearGroundM, and the road's half-width there (420 t px) is kRoadHalfM. Heights
// use the same scale, which puts the camera span * kRoadHalfM / 420 metres (2.3 m at 640x360) above ground.
constexpr double kNearGroundM = 4.0;
constexpr double kRoadHalfM = 5.0;
constexpr double kRoadHalfPx = 420.0;
constexpr double kNearestM = 4.6;  // nearer objects are drawn here, just above the bottom row (t = 0.85)

struct DriveCamera {
  int horizon = 0, span = 0, vanishing_x = 0;
  static double t_at(double distance_m) { return kNearGroundM / std::max(kNearestM, distance_m) - 0.02; }
  static double px_per_m(double t) { return kRoadHalfPx / kRoadHalfM * t; }
  [[nodiscard]] double height_m() const { return span * kRoadHalfM / kRoadHalfPx; }
  [[nodiscard]] double ground_y(double t) const { return horizon + t * span - 0.5; }
  [[nodiscard]] double x_at(double t, double lateral_m) const { return vanishing_x + px_per_m(t) * lateral_m; }
};

int round_to_int(double v) { return static_cast<int>(std::lround(v)); }
// std::clamp with lo > hi is undefined; a frame too small for the object keeps it at lo.
int clamp_int(int v, int lo, int hi) { return hi < lo ? lo : std::clamp(v, lo, hi); }

}  // namespace

Scene make_drive_scene(const DriveSceneSpec& spec) {
  Scene s;
  s.width = spec.width;
  s.height = spec.height;
  s.horizon = spec.horizon;
  // The road ahead turning left puts its far end, the vanishing point, left of the centre.
  s.vanishing_x = spec.width / 2 - round_to_int(std::clamp(spec.bend_rad * 180.0, -120.0, 120.0));
  s.daylight = spec.daylight;
  // A dash Z metres ahead sits at renderer depth Z / kNearGroundM; driving d metres brings it d nearer,
  // so the phase advances by 0.9 d / kNearGroundM and the paint stays put on the ground.
  s.dash_phase = std::fmod(0.9 * std::max(0.0, spec.travelled_m) / kNearGroundM, 1.0);
  s.texture_seed = spec.scenery_seed;
  const DriveCamera cam{s.horizon, s.height - s.horizon, s.vanishing_x};

  if (spec.light) {
    const DriveLight& l = *spec.light;
    const double t = DriveCamera::t_at(l.distance_m + kSignalBeyondStopLineM);
    // True size would be 2 px at 60 m; grow it like perspective does (slowly far out, fast near).
    const double nearness = 1.0 - std::clamp(l.distance_m / 60.0, 0.0, 1.0);
    const int w = round_to_int(10.0 + 26.0 * std::pow(nearness, 1.5));
    const int h = round_to_int(w * 2.7);
    const double centre_height_m = l.hanging ? 5.5 : 4.2;
    const double cx = cam.x_at(t, l.lateral_m);
    const double cy = s.horizon + DriveCamera::px_per_m(t) * (cam.height_m() - centre_height_m);
    TrafficLight light;
    light.state = l.state;
    light.hanging = l.hanging;
    // In the sky, clear of the frame's edges: its pole or wire is drawn from the housing outwards.
    light.housing = {clamp_int(round_to_int(cx - w / 2.0), 4, s.width - w - 4),
                     std::max(4, std::min(round_to_int(cy - h / 2.0), s.horizon - h - 4)), w, h};
    s.lights.push_back(light);
  }
  for (const DriveObject& o : spec.pedestrians) {
    const double t = DriveCamera::t_at(o.distance_m);
    Pedestrian p;
    p.feet_y = std::min(s.height - 3, round_to_int(cam.ground_y(t)));
    p.height = std::min(p.feet_y - 2, std::max(24, round_to_int(1.75 * 1.25 * DriveCamera::px_per_m(t))));
    const int half = static_cast<int>(std::ceil(kHalfWidth * p.height)) + 2;
    p.feet_x = clamp_int(round_to_int(cam.x_at(t, o.lateral_m)), half + 2, s.width - half - 2);
    s.pedestrians.push_back(p);
  }
  if (spec.cone) {
    const double t = DriveCamera::t_at(spec.cone->distance_m);
    Cone cone;
    cone.base_y = std::min(s.height - 3, round_to_int(cam.ground_y(t)));
    cone.height = std::min(cone.base_y - 2, std::max(12, round_to_int(0.75 * 1.5 * DriveCamera::px_per_m(t))));
    const int half = static_cast<int>(std::ceil(0.36 * cone.height)) + 2;
    cone.base_x = clamp_int(round_to_int(cam.x_at(t, spec.cone->lateral_m)), half + 2, s.width - half - 2);
    s.cones.push_back(cone);
  }
  return s;
}

ImageRGB8 render_scene(const Scene& s) {
  Canvas c(s.width, s.height);
  draw_sky(c, s);
  draw_skyline(c, s);
  draw_ground(c, s);
  for (const TrafficLight& light : s.lights) draw_light(c, s, light);
  for (const Cone& cone : s.cones) draw_cone(c, cone);
  for (const Pedestrian& p : s.pedestrians) draw_pedestrian(c, p);
  return to_rgb8(c, s.texture_seed);
}

}  // namespace navee::demo
