#pragma once
// The demo renderer's drawing surface (internal to navee_demo_scene): a float RGB canvas, the scene's
// light (ambient colour and fog), and a painter that draws shapes in an object's own unit box, clipped to
// it, so that an object's labelled box is by construction the extent of its pixels.

#include "demo_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace navee::demo::draw {

// Trivial (no member initialisers), so that a canvas of them is zeroed by one memset.
struct Rgb {
  float r, g, b;
};
inline Rgb mix(Rgb a, Rgb b, float t) { return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t}; }
inline Rgb scale(Rgb c, float k) { return {c.r * k, c.g * k, c.b * k}; }
inline Rgb times(Rgb a, Rgb b) { return {a.r * b.r, a.g * b.g, a.b * b.b}; }

// Float canvas: blending and glow without clipping until the frame is written out.
class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), px_(static_cast<size_t>(w) * static_cast<size_t>(h)) {}
  int width() const { return w_; }
  int height() const { return h_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w_ && y < h_; }
  Rgb& at(int x, int y) { return px_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)]; }
  Rgb* row(int y) { return px_.data() + static_cast<size_t>(y) * static_cast<size_t>(w_); }
  void blend(int x, int y, Rgb c, float alpha) {
    if (!inside(x, y) || alpha <= 0) return;
    Rgb& p = at(x, y);
    p = mix(p, c, std::min(alpha, 1.0f));
  }
  void add(int x, int y, Rgb c, float k) {
    if (!inside(x, y) || k <= 0) return;
    Rgb& p = at(x, y);
    p = {p.r + c.r * k, p.g + c.g * k, p.b + c.b * k};
  }
  void fill_rect(int x0, int y0, int w, int h, Rgb c) {
    for (int y = std::max(0, y0); y < std::min(h_, y0 + h); ++y)
      for (int x = std::max(0, x0); x < std::min(w_, x0 + w); ++x) at(x, y) = c;
  }
  // A disc with a one-pixel antialiased edge.
  void disc(float cx, float cy, float radius, Rgb c) {
    for (int y = static_cast<int>(std::floor(cy - radius - 1)); y <= static_cast<int>(cy + radius + 1); ++y)
      for (int x = static_cast<int>(std::floor(cx - radius - 1)); x <= static_cast<int>(cx + radius + 1); ++x) {
        const float d = std::hypot(x + 0.5f - cx, y + 0.5f - cy);
        blend(x, y, c, std::clamp(radius + 0.5f - d, 0.0f, 1.0f));
      }
  }

 private:
  int w_, h_;
  std::vector<Rgb> px_;
};

// How the scene's light changes a surface: ambient colour (day, dusk, night) and fog that grows with
// distance (`far`: 0 at the camera, 1 at the horizon).
struct Shade {
  Rgb ambient{1, 1, 1};
  Rgb fog_colour{200, 200, 200};
  float fog = 0;  // fog density: the share of fog colour at the horizon
  Rgb surface(Rgb material, float far) const { return fogged(times(material, ambient), far); }
  // Lit lamps and headlights: their own light, dimmed by fog only.
  Rgb emissive(Rgb light, float far) const { return fogged(light, far); }
  Rgb fogged(Rgb c, float far) const { return mix(c, fog_colour, fog * std::clamp(far, 0.0f, 1.0f)); }
};

// Draws in an object's unit box: u from 0 (left) to 1 (right), v from 0 (top) to 1 (bottom) of `box`;
// nothing lands outside the box. Colours are materials, shaded by the scene's light at the object's
// distance.
class Painter {
 public:
  Painter(Canvas& c, const Shade& shade, Rect box, float far, bool mirror = false)
      : c_(c), shade_(shade), box_(box), far_(far), mirror_(mirror) {}
  int width() const { return box_.width; }
  int height() const { return box_.height; }
  Rgb shaded(Rgb material) const { return shade_.surface(material, far_); }

  // Axis-aligned rectangle [u0, u1] x [v0, v1], antialiased at fractional edges.
  void rect(float u0, float v0, float u1, float v1, Rgb material) { rect_raw(u0, v0, u1, v1, shaded(material)); }
  void rect_emissive(float u0, float v0, float u1, float v1, Rgb light) {
    rect_raw(u0, v0, u1, v1, shade_.emissive(light, far_));
  }
  // Ellipse centred at (u, v) with radii (ru, rv) in unit-box units.
  void ellipse(float u, float v, float ru, float rv, Rgb material) { ellipse_raw(u, v, ru, rv, shaded(material)); }
  void ellipse_emissive(float u, float v, float ru, float rv, Rgb light) {
    ellipse_raw(u, v, ru, rv, shade_.emissive(light, far_));
  }
  // A ring (wheel tyre): outer radius r, thickness t, both in units of the box's height, circular in pixels.
  void ring(float u, float v, float r, float t, Rgb material);
  // A thick segment between two points; `thickness` in units of the box's height.
  void segment(float u0, float v0, float u1, float v1, float thickness, Rgb material);
  // A convex quadrilateral (corners in order).
  void quad(const float (&u)[4], const float (&v)[4], Rgb material);

 private:
  float px(float u) const { return box_.x + (mirror_ ? 1.0f - u : u) * box_.width; }
  float py(float v) const { return box_.y + v * box_.height; }
  bool in_box(int x, int y) const {
    return x >= box_.x && y >= box_.y && x < box_.x + box_.width && y < box_.y + box_.height;
  }
  void put(int x, int y, Rgb c, float alpha) {
    if (in_box(x, y)) c_.blend(x, y, c, alpha);
  }
  void rect_raw(float u0, float v0, float u1, float v1, Rgb c);
  void ellipse_raw(float u, float v, float ru, float rv, Rgb c);

  Canvas& c_;
  const Shade& shade_;
  Rect box_;
  float far_;
  bool mirror_;
};

// One object in its box (demo_objects.cpp), and the occluder in front of it when it has one.
void draw_object(Canvas& c, const Shade& shade, const SceneObject& o);
void draw_occluder(Canvas& c, const Shade& shade, const SceneObject& o);

}  // namespace navee::demo::draw
