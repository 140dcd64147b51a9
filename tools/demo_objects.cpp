// The demo's road users, animals and distractors, each drawn in its own box (see demo_scene.hpp). Every
// kind has a silhouette of its own at 64-96 pixels: an upright person; a person over two wheels; a wide
// body on wheels with windows (car: low with a cabin; truck: cab and a tall box; bus: long, a band of
// windows); a four-legged body with a head in front (dog: small; deer: thin legs and antlers; cow: large,
// patched); and distractors with other shapes (a cone, a bin, a striped barrier). Proportions are
// fractions of the box, so that the box is the drawn extent at every size.

#include "demo_canvas.hpp"

#include <array>
#include <cstdint>

namespace navee::demo::draw {

void Painter::rect_raw(float u0, float v0, float u1, float v1, Rgb c) {
  float x0 = px(u0), x1 = px(u1);
  if (x1 < x0) std::swap(x0, x1);
  const float y0 = py(v0), y1 = py(v1);
  for (int y = static_cast<int>(std::floor(y0)); y < static_cast<int>(std::ceil(y1)); ++y) {
    const float cy = std::min(y + 1.0f, y1) - std::max(static_cast<float>(y), y0);
    for (int x = static_cast<int>(std::floor(x0)); x < static_cast<int>(std::ceil(x1)); ++x) {
      const float cx = std::min(x + 1.0f, x1) - std::max(static_cast<float>(x), x0);
      put(x, y, c, cx * cy);
    }
  }
}

void Painter::ellipse_raw(float u, float v, float ru, float rv, Rgb c) {
  const float cx = px(u), cy = py(v);
  const float a = std::max(0.5f, ru * box_.width), b = std::max(0.5f, rv * box_.height);
  const float edge = std::min(a, b);
  for (int y = static_cast<int>(std::floor(cy - b)); y <= static_cast<int>(std::ceil(cy + b)); ++y)
    for (int x = static_cast<int>(std::floor(cx - a)); x <= static_cast<int>(std::ceil(cx + a)); ++x) {
      const float dx = (x + 0.5f - cx) / a, dy = (y + 0.5f - cy) / b;
      const float d = std::sqrt(dx * dx + dy * dy);
      put(x, y, c, std::clamp((1.0f - d) * edge + 0.5f, 0.0f, 1.0f));
    }
}

void Painter::ring(float u, float v, float r, float t, Rgb material) {
  const Rgb c = shaded(material);
  const float cx = px(u), cy = py(v), outer = r * box_.height, inner = (r - t) * box_.height;
  for (int y = static_cast<int>(std::floor(cy - outer)); y <= static_cast<int>(std::ceil(cy + outer)); ++y)
    for (int x = static_cast<int>(std::floor(cx - outer)); x <= static_cast<int>(std::ceil(cx + outer)); ++x) {
      const float d = std::hypot(x + 0.5f - cx, y + 0.5f - cy);
      put(x, y, c, std::clamp(outer + 0.5f - d, 0.0f, 1.0f) * std::clamp(d - inner + 0.5f, 0.0f, 1.0f));
    }
}

void Painter::segment(float u0, float v0, float u1, float v1, float thickness, Rgb material) {
  const Rgb c = shaded(material);
  const float ax = px(u0), ay = py(v0), bx = px(u1), by = py(v1);
  const float half = std::max(0.5f, thickness * box_.height / 2);
  const float dx = bx - ax, dy = by - ay, len2 = std::max(1e-6f, dx * dx + dy * dy);
  for (int y = static_cast<int>(std::floor(std::min(ay, by) - half)); y <= static_cast<int>(std::ceil(std::max(ay, by) + half)); ++y)
    for (int x = static_cast<int>(std::floor(std::min(ax, bx) - half)); x <= static_cast<int>(std::ceil(std::max(ax, bx) + half)); ++x) {
      const float qx = x + 0.5f - ax, qy = y + 0.5f - ay;
      const float s = std::clamp((qx * dx + qy * dy) / len2, 0.0f, 1.0f);
      const float d = std::hypot(qx - s * dx, qy - s * dy);
      put(x, y, c, std::clamp(half + 0.5f - d, 0.0f, 1.0f));
    }
}

void Painter::quad(const float (&u)[4], const float (&v)[4], Rgb material) {
  const Rgb c = shaded(material);
  std::array<float, 4> x{}, y{};
  for (size_t i = 0; i < 4; ++i) {
    x[i] = px(u[i]);
    y[i] = py(v[i]);
  }
  // Orientation: mirroring flips it; the inside is where every edge's signed distance agrees.
  float area = 0;
  for (size_t i = 0; i < 4; ++i) area += x[i] * y[(i + 1) % 4] - x[(i + 1) % 4] * y[i];
  const float sign = area >= 0 ? 1.0f : -1.0f;
  const auto [xmin, xmax] = std::minmax_element(x.begin(), x.end());
  const auto [ymin, ymax] = std::minmax_element(y.begin(), y.end());
  for (int py_ = static_cast<int>(std::floor(*ymin)); py_ <= static_cast<int>(std::ceil(*ymax)); ++py_)
    for (int px_ = static_cast<int>(std::floor(*xmin)); px_ <= static_cast<int>(std::ceil(*xmax)); ++px_) {
      float inside = 1e9f;
      for (size_t i = 0; i < 4; ++i) {
        const size_t j = (i + 1) % 4;
        const float ex = x[j] - x[i], ey = y[j] - y[i], len = std::max(1e-6f, std::hypot(ex, ey));
        const float d = sign * (ex * (py_ + 0.5f - y[i]) - ey * (px_ + 0.5f - x[i])) / len;
        inside = std::min(inside, d);
      }
      put(px_, py_, c, std::clamp(inside + 0.5f, 0.0f, 1.0f));
    }
}

namespace {

uint32_t pick(uint32_t look, uint32_t salt, uint32_t n) {
  uint32_t z = (look ^ (salt * 0x9E3779B9u)) * 0x85EBCA6Bu;
  z ^= z >> 13;
  z *= 0xC2B2AE35u;
  z ^= z >> 16;
  return z % n;
}
template <size_t N>
Rgb pick_from(const std::array<Rgb, N>& palette, uint32_t look, uint32_t salt) {
  return palette[pick(look, salt, static_cast<uint32_t>(N))];
}
// A value in [lo, hi] from the look, for proportions.
float vary(uint32_t look, uint32_t salt, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(pick(look, salt, 1001)) / 1000.0f;
}

constexpr std::array<Rgb, 9> kCoats = {{{48, 52, 72},   {165, 40, 40},  {50, 105, 60},  {185, 160, 120}, {110, 110, 118},
                                        {215, 195, 45}, {105, 60, 125}, {200, 110, 40}, {235, 235, 230}}};
constexpr std::array<Rgb, 4> kTrousers = {{{38, 38, 44}, {50, 68, 110}, {92, 72, 52}, {70, 70, 74}}};
constexpr std::array<Rgb, 4> kSkin = {{{232, 192, 160}, {196, 146, 112}, {140, 98, 70}, {96, 66, 48}}};
constexpr std::array<Rgb, 4> kHair = {{{40, 30, 25}, {90, 60, 30}, {200, 170, 110}, {20, 20, 22}}};
constexpr std::array<Rgb, 8> kPaint = {{{185, 30, 30},  {30, 60, 150}, {225, 225, 228}, {25, 25, 28},
                                        {150, 152, 158}, {40, 110, 60}, {210, 170, 40},  {95, 40, 110}}};
constexpr std::array<Rgb, 5> kBusPaint = {{{230, 185, 20}, {200, 35, 35}, {30, 85, 170}, {240, 240, 235}, {30, 135, 80}}};
constexpr std::array<Rgb, 4> kCargo = {{{235, 235, 232}, {170, 172, 178}, {40, 75, 140}, {175, 50, 40}}};
constexpr std::array<Rgb, 4> kBike = {{{200, 30, 30}, {30, 90, 190}, {30, 30, 30}, {220, 220, 220}}};
constexpr std::array<Rgb, 4> kDog = {{{140, 95, 55}, {30, 28, 26}, {215, 190, 140}, {235, 232, 225}}};
constexpr std::array<Rgb, 3> kBin = {{{40, 90, 55}, {60, 62, 68}, {35, 70, 140}}};
constexpr Rgb kGlass = {45, 60, 80}, kTyre = {22, 22, 24}, kHub = {150, 150, 155}, kDark = {30, 30, 32};
constexpr Rgb kTail = {150, 20, 20}, kTailLit = {255, 40, 30}, kHeadLit = {255, 250, 225}, kHead = {210, 210, 190};
constexpr Rgb kPlate = {230, 230, 225};

bool night_like(const Shade& s) { return s.ambient.r + s.ambient.g + s.ambient.b < 1.6f; }

void pedestrian(Painter& p, uint32_t look) {
  const Rgb coat = pick_from(kCoats, look, 1), legs = pick_from(kTrousers, look, 2);
  const Rgb skin = pick_from(kSkin, look, 3), hair = pick_from(kHair, look, 4);
  const float stride = vary(look, 5, 0.05f, 0.32f);  // how far apart the feet are (walking or standing)
  // Legs from the hips to the feet, then the torso and sleeves, hands, the head with hair on top.
  p.segment(0.40f, 0.54f, 0.5f - stride, 0.96f, 0.075f, legs);
  p.segment(0.60f, 0.54f, 0.5f + stride, 0.96f, 0.075f, legs);
  p.rect(0.5f - stride - 0.16f, 0.955f, 0.5f - stride + 0.12f, 1.0f, kDark);
  p.rect(0.5f + stride - 0.12f, 0.955f, 0.5f + stride + 0.16f, 1.0f, kDark);
  p.rect(0.20f, 0.17f, 0.80f, 0.58f, coat);
  p.rect(0.0f, 0.19f, 0.18f, 0.50f, coat);
  p.rect(0.82f, 0.19f, 1.0f, 0.50f, coat);
  p.rect(0.02f, 0.50f, 0.16f, 0.55f, skin);
  p.rect(0.84f, 0.50f, 0.98f, 0.55f, skin);
  p.ellipse(0.5f, 0.095f, 0.24f, 0.08f, skin);
  p.ellipse(0.5f, 0.06f, 0.22f, 0.06f, hair);
}

// Faces right (the painter mirrors it): rear wheel at the left, front wheel at the right.
void cyclist(Painter& p, uint32_t look) {
  const Rgb frame = pick_from(kBike, look, 1), coat = pick_from(kCoats, look, 2), legs = pick_from(kTrousers, look, 3);
  const Rgb skin = pick_from(kSkin, look, 4);
  const float r = 0.21f;  // wheel radius in units of the box's height (the box is about square)
  const float rear_u = r * p.height() / std::max(1, p.width()), front_u = 1.0f - rear_u, hub_v = 1.0f - r;
  p.ring(rear_u, hub_v, r, 0.035f, kTyre);
  p.ring(front_u, hub_v, r, 0.035f, kTyre);
  p.segment(rear_u, hub_v, 0.45f, hub_v + 0.02f, 0.03f, frame);  // chain stay
  p.segment(rear_u, hub_v, 0.38f, 0.52f, 0.03f, frame);          // seat stay
  p.segment(0.38f, 0.52f, 0.45f, hub_v + 0.02f, 0.035f, frame);  // seat tube
  p.segment(0.38f, 0.54f, 0.72f, 0.50f, 0.035f, frame);          // top tube
  p.segment(0.45f, hub_v + 0.02f, 0.72f, 0.50f, 0.035f, frame);  // down tube
  p.segment(0.72f, 0.46f, front_u, hub_v, 0.03f, frame);         // fork
  p.segment(0.70f, 0.44f, 0.78f, 0.42f, 0.03f, kDark);           // handlebar
  // The rider: a leg down to the pedal, the torso leaning forward, an arm to the bar, the head.
  p.segment(0.40f, 0.47f, 0.56f, 0.62f, 0.08f, legs);
  p.segment(0.56f, 0.62f, 0.50f, 0.86f, 0.07f, legs);
  p.segment(0.40f, 0.45f, 0.56f, 0.20f, 0.16f, coat);
  p.segment(0.57f, 0.22f, 0.75f, 0.42f, 0.06f, coat);
  p.ellipse(0.62f, 0.09f, 0.09f * p.height() / std::max(1, p.width()), 0.09f, skin);
  p.ellipse(0.62f, 0.06f, 0.09f * p.height() / std::max(1, p.width()), 0.06f, pick_from(kCoats, look, 6));  // helmet
}

void wheel(Painter& p, float u, float r, float hub_share) {
  p.ring(u, 1.0f - r, r, r, kTyre);
  p.ellipse(u, 1.0f - r, r * hub_share * p.height() / std::max(1, p.width()), r * hub_share, kHub);
}

// Side views face right; rear views are symmetric.
void car_side(Painter& p, uint32_t look, bool night) {
  const Rgb paint = pick_from(kPaint, look, 1);
  const float r = 0.22f, ru = r * p.height() / std::max(1, p.width());
  const float roof0 = vary(look, 2, 0.22f, 0.30f), roof1 = vary(look, 3, 0.66f, 0.74f);
  p.quad({0.14f, roof0, roof1, 0.86f}, {0.40f, 0.0f, 0.0f, 0.40f}, paint);
  p.quad({0.20f, roof0 + 0.03f, 0.48f, 0.48f}, {0.38f, 0.07f, 0.07f, 0.38f}, kGlass);
  p.quad({0.52f, 0.52f, roof1 - 0.03f, 0.80f}, {0.38f, 0.07f, 0.07f, 0.38f}, kGlass);
  p.rect(0.0f, 0.38f, 1.0f, 0.80f, paint);
  p.rect(0.0f, 0.72f, 1.0f, 0.80f, scale(paint, 0.6f));
  p.rect(0.20f - ru * 1.25f, 0.62f, 0.20f + ru * 1.25f, 0.80f, kDark);  // wheel arches
  p.rect(0.80f - ru * 1.25f, 0.62f, 0.80f + ru * 1.25f, 0.80f, kDark);
  wheel(p, 0.20f, r, 0.45f);
  wheel(p, 0.80f, r, 0.45f);
  if (night) {
    p.rect_emissive(0.965f, 0.44f, 1.0f, 0.54f, kHeadLit);
    p.rect_emissive(0.0f, 0.44f, 0.03f, 0.54f, kTailLit);
  } else {
    p.rect(0.965f, 0.44f, 1.0f, 0.54f, kHead);
    p.rect(0.0f, 0.44f, 0.03f, 0.54f, kTail);
  }
}

void car_rear(Painter& p, uint32_t look, bool night) {
  const Rgb paint = pick_from(kPaint, look, 1);
  p.rect(0.03f, 0.86f, 0.22f, 1.0f, kTyre);
  p.rect(0.78f, 0.86f, 0.97f, 1.0f, kTyre);
  p.quad({0.06f, 0.18f, 0.82f, 0.94f}, {0.44f, 0.0f, 0.0f, 0.44f}, paint);
  p.quad({0.14f, 0.22f, 0.78f, 0.86f}, {0.40f, 0.07f, 0.07f, 0.40f}, kGlass);
  p.rect(0.0f, 0.42f, 1.0f, 0.86f, paint);
  p.rect(0.0f, 0.74f, 1.0f, 0.86f, kDark);  // bumper
  p.rect(0.40f, 0.58f, 0.60f, 0.68f, kPlate);
  if (night) {
    p.rect_emissive(0.03f, 0.47f, 0.22f, 0.58f, kTailLit);
    p.rect_emissive(0.78f, 0.47f, 0.97f, 0.58f, kTailLit);
  } else {
    p.rect(0.03f, 0.47f, 0.22f, 0.58f, kTail);
    p.rect(0.78f, 0.47f, 0.97f, 0.58f, kTail);
  }
}

void truck_side(Painter& p, uint32_t look, bool night) {
  const Rgb cab = pick_from(kPaint, look, 1), cargo = pick_from(kCargo, look, 2);
  const float r = 0.14f;
  p.rect(0.0f, 0.0f, 0.76f, 0.80f, cargo);
  p.rect(0.0f, 0.0f, 0.76f, 0.03f, scale(cargo, 0.75f));
  for (float u = 0.15f; u < 0.75f; u += 0.15f) p.rect(u, 0.03f, u + 0.008f, 0.78f, scale(cargo, 0.8f));
  p.quad({0.78f, 0.78f, 0.95f, 1.0f}, {0.86f, 0.22f, 0.22f, 0.45f}, cab);
  p.rect(0.78f, 0.45f, 1.0f, 0.86f, cab);
  p.quad({0.83f, 0.83f, 0.94f, 0.975f}, {0.46f, 0.28f, 0.28f, 0.46f}, kGlass);
  p.rect(0.0f, 0.78f, 1.0f, 0.86f, kDark);  // chassis
  wheel(p, 0.12f, r, 0.45f);
  wheel(p, 0.26f, r, 0.45f);
  wheel(p, 0.87f, r, 0.45f);
  if (night) p.rect_emissive(0.975f, 0.62f, 1.0f, 0.70f, kHeadLit);
}

void truck_rear(Painter& p, uint32_t look, bool night) {
  const Rgb cargo = pick_from(kCargo, look, 2);
  p.rect(0.04f, 0.88f, 0.28f, 1.0f, kTyre);
  p.rect(0.72f, 0.88f, 0.96f, 1.0f, kTyre);
  p.rect(0.0f, 0.0f, 1.0f, 0.82f, cargo);
  p.rect(0.49f, 0.03f, 0.51f, 0.80f, scale(cargo, 0.6f));  // the doors' seam
  p.rect(0.2f, 0.1f, 0.22f, 0.75f, scale(cargo, 0.75f));
  p.rect(0.78f, 0.1f, 0.80f, 0.75f, scale(cargo, 0.75f));
  p.rect(0.02f, 0.82f, 0.98f, 0.88f, kDark);
  const Rgb tail = night ? kTailLit : kTail;
  if (night) {
    p.rect_emissive(0.05f, 0.83f, 0.16f, 0.87f, tail);
    p.rect_emissive(0.84f, 0.83f, 0.95f, 0.87f, tail);
  } else {
    p.rect(0.05f, 0.83f, 0.16f, 0.87f, tail);
    p.rect(0.84f, 0.83f, 0.95f, 0.87f, tail);
  }
}

void bus_side(Painter& p, uint32_t look, bool night) {
  const Rgb paint = pick_from(kBusPaint, look, 1);
  const float r = 0.15f;
  p.rect(0.0f, 0.0f, 1.0f, 0.88f, paint);
  p.rect(0.0f, 0.0f, 1.0f, 0.04f, scale(paint, 0.8f));
  // A band of windows along the whole side, the door near the front.
  for (float u = 0.03f; u < 0.86f; u += 0.092f) p.rect(u, 0.14f, u + 0.078f, 0.46f, kGlass);
  p.rect(0.875f, 0.14f, 0.945f, 0.84f, kGlass);
  p.rect(0.955f, 0.10f, 1.0f, 0.50f, kGlass);  // windscreen
  p.rect(0.0f, 0.80f, 1.0f, 0.88f, scale(paint, 0.55f));
  wheel(p, 0.16f, r, 0.45f);
  wheel(p, 0.78f, r, 0.45f);
  if (night) p.rect_emissive(0.98f, 0.66f, 1.0f, 0.74f, kHeadLit);
}

void bus_rear(Painter& p, uint32_t look, bool night) {
  const Rgb paint = pick_from(kBusPaint, look, 1);
  p.rect(0.05f, 0.88f, 0.25f, 1.0f, kTyre);
  p.rect(0.75f, 0.88f, 0.95f, 1.0f, kTyre);
  p.rect(0.0f, 0.0f, 1.0f, 0.88f, paint);
  p.rect(0.12f, 0.03f, 0.88f, 0.11f, kDark);  // destination sign
  p.rect(0.16f, 0.045f, 0.84f, 0.095f, night ? Rgb{255, 180, 40} : Rgb{200, 150, 40});
  p.rect(0.06f, 0.15f, 0.94f, 0.45f, kGlass);  // rear window
  p.rect(0.25f, 0.58f, 0.75f, 0.72f, scale(paint, 0.6f));  // engine grille
  p.rect(0.38f, 0.74f, 0.62f, 0.81f, kPlate);
  if (night) {
    p.rect_emissive(0.04f, 0.60f, 0.12f, 0.76f, kTailLit);
    p.rect_emissive(0.88f, 0.60f, 0.96f, 0.76f, kTailLit);
  } else {
    p.rect(0.04f, 0.60f, 0.12f, 0.76f, kTail);
    p.rect(0.88f, 0.60f, 0.96f, 0.76f, kTail);
  }
}

// Quadrupeds face right: legs to the ground, a body, the head in front, a tail behind.
void dog(Painter& p, uint32_t look) {
  const Rgb coat = pick_from(kDog, look, 1);
  const Rgb dark = scale(coat, 0.7f);
  for (const float u : {0.22f, 0.32f}) p.segment(u, 0.50f, u - 0.02f, 0.97f, 0.10f, dark);
  for (const float u : {0.60f, 0.70f}) p.segment(u, 0.50f, u + 0.02f, 0.97f, 0.10f, coat);
  p.ellipse(0.46f, 0.48f, 0.32f, 0.17f, coat);
  p.segment(0.72f, 0.42f, 0.82f, 0.25f, 0.14f, coat);  // neck
  p.ellipse(0.84f, 0.22f, 0.11f, 0.14f, coat);
  p.rect(0.88f, 0.20f, 1.0f, 0.32f, coat);                              // muzzle
  p.quad({0.76f, 0.80f, 0.86f, 0.84f}, {0.14f, 0.0f, 0.02f, 0.16f}, dark);  // ear
  p.segment(0.15f, 0.42f, 0.02f, 0.20f, 0.07f, coat);                   // tail up
  p.ellipse(0.97f, 0.22f, 0.03f, 0.04f, kDark);                         // nose
}

void deer(Painter& p, uint32_t look) {
  const Rgb coat = mix({150, 100, 60}, {120, 85, 55}, vary(look, 1, 0.0f, 1.0f)), belly = {225, 210, 185};
  // Hind legs slant back to the box's rear edge, forelegs straight down.
  p.segment(0.26f, 0.52f, 0.02f, 0.99f, 0.035f, scale(coat, 0.85f));
  p.segment(0.33f, 0.52f, 0.16f, 0.99f, 0.035f, scale(coat, 0.85f));
  for (const float u : {0.60f, 0.68f}) p.segment(u, 0.52f, u, 0.99f, 0.035f, scale(coat, 0.85f));
  p.ellipse(0.45f, 0.52f, 0.28f, 0.12f, coat);
  p.ellipse(0.45f, 0.58f, 0.20f, 0.05f, belly);
  p.segment(0.66f, 0.48f, 0.80f, 0.26f, 0.08f, coat);  // neck
  p.ellipse(0.84f, 0.25f, 0.07f, 0.06f, coat);
  p.segment(0.86f, 0.26f, 0.98f, 0.30f, 0.05f, coat);  // snout
  // Antlers: a fork up from the head to the top of the box.
  const Rgb antler = {205, 190, 160};
  p.segment(0.82f, 0.21f, 0.76f, 0.0f, 0.025f, antler);
  p.segment(0.79f, 0.11f, 0.68f, 0.04f, 0.02f, antler);
  p.segment(0.85f, 0.21f, 0.88f, 0.02f, 0.02f, antler);
  p.ellipse(0.18f, 0.46f, 0.03f, 0.04f, belly);  // white tail
}

void cow(Painter& p, uint32_t look) {
  const Rgb white = {235, 233, 228}, patch = pick(look, 1, 2) == 0 ? Rgb{25, 24, 24} : Rgb{120, 60, 35};
  for (const float u : {0.14f, 0.24f, 0.62f, 0.72f}) p.segment(u, 0.6f, u, 0.97f, 0.09f, white);
  for (const float u : {0.14f, 0.24f, 0.62f, 0.72f}) p.rect(u - 0.025f, 0.94f, u + 0.025f, 1.0f, kDark);  // hooves
  p.rect(0.05f, 0.12f, 0.80f, 0.66f, white);
  p.ellipse(0.05f, 0.39f, 0.05f, 0.27f, white);
  p.ellipse(0.30f, 0.30f, 0.12f, 0.12f, patch);
  p.ellipse(0.58f, 0.45f, 0.10f, 0.14f, patch);
  p.ellipse(0.15f, 0.55f, 0.06f, 0.07f, patch);
  p.ellipse(0.46f, 0.64f, 0.06f, 0.04f, {235, 170, 170});  // udder
  p.rect(0.80f, 0.20f, 0.88f, 0.48f, white);               // neck
  p.quad({0.84f, 0.84f, 1.0f, 1.0f}, {0.14f, 0.44f, 0.52f, 0.20f}, patch);  // head, lowered
  p.rect(0.93f, 0.40f, 1.0f, 0.52f, {210, 160, 150});                      // muzzle
  p.segment(0.86f, 0.16f, 0.82f, 0.0f, 0.03f, {230, 225, 200});             // horns
  p.segment(0.92f, 0.16f, 0.96f, 0.0f, 0.03f, {230, 225, 200});
  p.segment(0.01f, 0.20f, 0.0f, 0.58f, 0.025f, white);  // tail
}

void cone(Painter& p) {
  const Rgb orange = {235, 110, 30}, white = {235, 235, 230};
  // The body tapers from the base plate up to the tip: half-width (0.03 + 0.25 up) of the height.
  const float k = static_cast<float>(p.height()) / std::max(1, p.width());
  const auto half = [&](float v) { return (0.03f + 0.25f * v) * k; };
  p.quad({0.5f - half(0.0f), 0.5f + half(0.0f), 0.5f + half(0.92f), 0.5f - half(0.92f)}, {0.0f, 0.0f, 0.92f, 0.92f},
         orange);
  p.quad({0.5f - half(0.40f), 0.5f + half(0.40f), 0.5f + half(0.55f), 0.5f - half(0.55f)}, {0.40f, 0.40f, 0.55f, 0.55f},
         white);
  p.rect(0.0f, 0.92f, 1.0f, 1.0f, {40, 40, 40});
}

void bin(Painter& p, uint32_t look) {
  const Rgb body = pick_from(kBin, look, 1);
  p.quad({0.08f, 0.92f, 0.86f, 0.14f}, {0.10f, 0.10f, 1.0f, 1.0f}, body);
  p.rect(0.0f, 0.03f, 1.0f, 0.13f, scale(body, 0.8f));
  p.rect(0.38f, 0.0f, 0.62f, 0.04f, kDark);
  p.rect(0.12f, 0.86f, 0.30f, 1.0f, kDark);  // wheel
}

void barrier(Painter& p) {
  const Rgb red = {210, 35, 30}, white = {240, 240, 235};
  p.segment(0.10f, 0.30f, 0.04f, 0.99f, 0.06f, {60, 60, 62});
  p.segment(0.10f, 0.30f, 0.18f, 0.99f, 0.06f, {60, 60, 62});
  p.segment(0.90f, 0.30f, 0.82f, 0.99f, 0.06f, {60, 60, 62});
  p.segment(0.90f, 0.30f, 0.96f, 0.99f, 0.06f, {60, 60, 62});
  for (int k = 0; k < 8; ++k) {
    const float u = k / 8.0f;
    p.quad({u, u + 0.125f, u + 0.125f, u}, {0.0f, 0.0f, 0.36f, 0.36f}, k % 2 == 0 ? red : white);
  }
}

}  // namespace

void draw_object(Canvas& c, const Shade& shade, const SceneObject& o) {
  Painter p(c, shade, o.box, o.far, o.view == View::Side && o.facing_left);
  const bool night = night_like(shade);
  switch (o.kind) {
    case ObjectKind::Pedestrian: pedestrian(p, o.look); break;
    case ObjectKind::Cyclist: cyclist(p, o.look); break;
    case ObjectKind::Car: o.view == View::Rear ? car_rear(p, o.look, night) : car_side(p, o.look, night); break;
    case ObjectKind::Truck: o.view == View::Rear ? truck_rear(p, o.look, night) : truck_side(p, o.look, night); break;
    case ObjectKind::Bus: o.view == View::Rear ? bus_rear(p, o.look, night) : bus_side(p, o.look, night); break;
    case ObjectKind::Dog: dog(p, o.look); break;
    case ObjectKind::Deer: deer(p, o.look); break;
    case ObjectKind::Cow: cow(p, o.look); break;
    case ObjectKind::Cone: cone(p); break;
    case ObjectKind::Bin: bin(p, o.look); break;
    case ObjectKind::Barrier: barrier(p); break;
  }
}

void draw_occluder(Canvas& c, const Shade& shade, const SceneObject& o) {
  if (o.occluded <= 0) return;
  const Rect& b = o.box;
  if (o.occluder_side == 0) {
    // A hedge in front, wider than the object, with a bumpy top.
    const int h = std::max(1, static_cast<int>(std::lround(o.occluded * b.height)));
    const Rect hedge{b.x - b.width / 5, b.y + b.height - h, b.width + 2 * (b.width / 5), h + std::max(1, b.height / 20)};
    Painter p(c, shade, hedge, std::max(0.0f, o.far - 0.02f));
    const Rgb leaf = {50, 95, 45};
    p.rect(0.0f, 0.25f, 1.0f, 1.0f, leaf);
    for (int k = 0; k < 6; ++k) p.ellipse((k + 0.5f) / 6, 0.25f, 0.1f, 0.25f, k % 2 == 0 ? leaf : scale(leaf, 0.85f));
    return;
  }
  // A grey post (a lamp post, a sign's pole) in front of one side.
  const int w = std::max(2, static_cast<int>(std::lround(o.occluded * b.width)));
  const int x = o.occluder_side == 1 ? b.x : b.x + b.width - w;
  const Rect post{x, std::max(0, b.y - b.height / 3), w, b.height + b.height / 3 + std::max(1, b.height / 20)};
  Painter p(c, shade, post, std::max(0.0f, o.far - 0.02f));
  p.rect(0.0f, 0.0f, 1.0f, 1.0f, {95, 98, 102});
  p.rect(0.15f, 0.0f, 0.35f, 1.0f, {130, 133, 138});
}

}  // namespace navee::demo::draw
