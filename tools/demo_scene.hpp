#pragma once
// Synthetic driving frames for the demo (navee-demo-scenes, navee-demo-drive): a road in perspective under a sky, lane
// markings, traffic lights (a dark housing with three lamps, at most one lit), sometimes a pedestrian and
// sometimes a traffic cone (the object that the pedestrian task's "no" records look at).
// Simple on purpose: what matters is that the pixels are real image files with real, exact boxes and
// labels, made deterministically at demo time, so that the whole offline pipeline runs without datasets.

#include <navee/core/image.hpp>

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace navee::demo {

// splitmix64: seedable and the same on every platform (std:: distributions are not).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next();
  double uniform();                  // [0, 1)
  int between(int lo, int hi);       // [lo, hi], inclusive
  bool chance(double p) { return uniform() < p; }

 private:
  uint64_t state_;
};

enum class LampState { Red, Yellow, Green, Off };
std::string_view lamp_label(LampState s);  // red | yellow | green | off (the traffic_light_state labels)

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
};

struct TrafficLight {
  Rect housing;          // the labelled box: exactly the housing's pixels
  LampState state = LampState::Off;
  bool hanging = false;  // over the road, on a wire from above; otherwise on a pole from the ground
};

struct Pedestrian {
  int feet_x = 0, feet_y = 0, height = 0;
  Rect box() const;  // every pixel of the silhouette, head to feet
};

struct Cone {
  int base_x = 0, base_y = 0, height = 0;
  Rect box() const;  // the cone and its base plate
};

struct Scene {
  int width = 640, height = 360;
  int horizon = 170;         // y of the vanishing point
  int vanishing_x = 320;
  double daylight = 1.0;     // sky and ground brightness
  double dash_phase = 0.0;   // where the centre-line dashes start
  uint64_t texture_seed = 0; // buildings on the horizon and pixel noise
  std::vector<TrafficLight> lights;
  std::vector<Pedestrian> pedestrians;
  std::vector<Cone> cones;
};

// A scene with `states.size()` lights (1 to 3) in distinct thirds of the frame, and a pedestrian when
// asked; without one there is always a cone, with one sometimes. Its layout comes from `rng`, the labels
// from the caller (who balances them over the set).
Scene make_scene(Rng& rng, const std::vector<LampState>& states, bool with_pedestrian);

// A frame of a recorded drive (navee-demo-drive): the objects are placed by their distance ahead through one
// fixed camera, so that consecutive frames move like video (things grow and slide outwards and downwards as
// they come nearer). Distances are metres along the road ahead of the camera; lateral offsets are metres to
// the right of the lane's centre (negative: left). The road is drawn 10 m wide with edge lines at +-4.3 m.
struct DriveLight {
  double distance_m = 0.0;  // to the stop line; the signal head stands kSignalBeyondStopLineM past it
  double lateral_m = 0.0;
  LampState state = LampState::Off;
  bool hanging = true;      // over the road, else on a pole at the roadside
};
inline constexpr double kSignalBeyondStopLineM = 8.0;

struct DriveObject {
  double distance_m = 0.0;  // nearer than the bottom row of the frame (about 4.5 m) is drawn at that row
  double lateral_m = 0.0;
};

struct DriveSceneSpec {
  int width = 640, height = 360;
  int horizon = 170;
  double daylight = 1.0;
  uint64_t scenery_seed = 0;  // buildings on the horizon and pixel noise
  double travelled_m = 0.0;   // distance driven so far: moves the centre-line dashes with the ground
  double bend_rad = 0.0;      // how far the road ahead turns (> 0: to the left); shifts the vanishing point
  std::optional<DriveLight> light;
  std::vector<DriveObject> pedestrians;  // people standing at the kerb
  std::optional<DriveObject> cone;
};

// Pixel layout of a drive frame; no randomness beyond the spec, so equal specs give equal scenes. The
// light's housing is drawn larger than its true size (10 px wide 60 m out, 36 px at the stop line), so
// that a camera-sized crop still shows which lamp is lit; people and cones keep to true perspective,
// somewhat enlarged, and are kept wholly inside the frame (their boxes too).
Scene make_drive_scene(const DriveSceneSpec& spec);

ImageRGB8 render_scene(const Scene& scene);

}  // namespace navee::demo
