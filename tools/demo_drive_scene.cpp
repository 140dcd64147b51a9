// Drive frames placed by distance through one fixed camera (see demo_drive_scene.hpp).

#include "demo_drive_scene.hpp"

#include <algorithm>
#include <cmath>

namespace navee::demo {
namespace {

// The drive camera, fitted to the renderer's ground: a ground point Z metres ahead lies on the row whose
// renderer depth 1/(t + 0.02) is Z / kNearGroundM, and the road's half-width there (420 t px at 640 wide)
// is kRoadHalfM. Heights use the same scale, which puts the camera span * kRoadHalfM / 420 metres (2.3 m
// at 640x360) above ground.
constexpr double kNearGroundM = 4.0;
constexpr double kRoadHalfM = 5.0;
constexpr double kRoadHalfPx = 420.0;
constexpr double kNearestM = 4.6;  // nearer objects are drawn here, just above the bottom row (t = 0.85)

struct DriveCamera {
  int horizon = 0, span = 0, vanishing_x = 0;
  double width_scale = 1.0;
  static double t_at(double distance_m) { return kNearGroundM / std::max(kNearestM, distance_m) - 0.02; }
  [[nodiscard]] double px_per_m(double t) const { return kRoadHalfPx / kRoadHalfM * t * width_scale; }
  [[nodiscard]] double height_m() const { return span * kRoadHalfM / (kRoadHalfPx * width_scale); }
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
  const double wk = spec.width / 640.0;
  // The road ahead turning left puts its far end, the vanishing point, left of the centre.
  s.vanishing_x = spec.width / 2 - round_to_int(std::clamp(spec.bend_rad * 180.0, -120.0, 120.0) * wk);
  s.conditions = spec.conditions;
  // A dash Z metres ahead sits at renderer depth Z / kNearGroundM; driving d metres brings it d nearer,
  // so the phase advances by 0.9 d / kNearGroundM and the paint stays put on the ground.
  s.dash_phase = std::fmod(0.9 * std::max(0.0, spec.travelled_m) / kNearGroundM, 1.0);
  s.texture_seed = spec.scenery_seed;
  const DriveCamera cam{s.horizon, s.height - s.horizon, s.vanishing_x, wk};

  if (spec.crosswalk_m && *spec.crosswalk_m > 0)
    s.crosswalk_y = std::min(s.height - 1, round_to_int(cam.ground_y(DriveCamera::t_at(*spec.crosswalk_m))));
  if (spec.light) {
    const DriveLight& l = *spec.light;
    const double t = DriveCamera::t_at(l.distance_m + kSignalBeyondStopLineM);
    // True size would be 2 px at 60 m; grow it like perspective does (slowly far out, fast near).
    const double nearness = 1.0 - std::clamp(l.distance_m / 60.0, 0.0, 1.0);
    const int across = round_to_int((10.0 + 26.0 * std::pow(nearness, 1.5)) * wk);
    const int along = round_to_int(across * 2.7);
    const int w = l.horizontal ? along : across, h = l.horizontal ? across : along;
    const double centre_height_m = l.hanging ? 5.5 : 4.2;
    const double cx = cam.x_at(t, l.lateral_m);
    const double cy = s.horizon + cam.px_per_m(t) * (cam.height_m() - centre_height_m);
    TrafficLight light;
    light.state = l.state;
    light.hanging = l.hanging;
    light.horizontal = l.horizontal;
    light.far = static_cast<float>(1.0 - nearness);
    // In the sky, clear of the frame's edges: its pole, wire or arm is drawn from the housing outwards.
    light.housing = {clamp_int(round_to_int(cx - w / 2.0), 4, s.width - w - 4),
                     std::max(4, std::min(round_to_int(cy - h / 2.0), s.horizon - h - 4)), w, h};
    s.lights.push_back(light);
  }
  std::vector<DriveObject> objects = spec.objects;
  std::stable_sort(objects.begin(), objects.end(),
                   [](const DriveObject& a, const DriveObject& b) { return a.distance_m > b.distance_m; });
  for (const DriveObject& d : objects) {
    const double t = DriveCamera::t_at(d.distance_m);
    const View view = category_of(d.kind) == Category::Vehicle ? d.view : View::Side;
    const ObjectSize size = object_size(d.kind, view);
    // Cones are small: drawn half as large again as the rest, so that their crop shows a cone.
    const double enlarge = d.kind == ObjectKind::Cone ? 1.5 : 1.25;
    SceneObject o;
    o.kind = d.kind;
    o.view = view;
    o.facing_left = d.facing_left;
    o.look = d.look;
    o.far = static_cast<float>(1.0 - t);
    const int bottom = std::min(s.height - 3, round_to_int(cam.ground_y(t)));
    const int min_height = d.kind == ObjectKind::Cone ? 20 : 28;  // as generate_frame's smallest (at 360 rows)
    int h = std::min(bottom - 2, std::max(round_to_int(min_height * s.height / 360.0),
                                          round_to_int(size.height_m * enlarge * cam.px_per_m(t))));
    int w = std::max(4, round_to_int(h * size.width_m / size.height_m));
    if (w > s.width - 8) {  // a bus side-on near the camera: keep it in the frame at its proportions
      w = s.width - 8;
      h = std::max(8, round_to_int(w * size.height_m / size.width_m));
    }
    const int centre = clamp_int(round_to_int(cam.x_at(t, d.lateral_m)), w / 2 + 3, s.width - (w - w / 2) - 3);
    o.box = {centre - w / 2, bottom - h, w, h};
    s.objects.push_back(o);
  }
  return s;
}

}  // namespace navee::demo
