#pragma once
// A frame of a recorded drive (navee-demo-drive): the scene context ahead (a traffic light as the route
// nears its stop line, people and cyclists at a crosswalk, vehicles and animals on the open road) placed by
// distance through one fixed camera, so that consecutive frames move like video (things grow and slide
// outwards and downwards as they come nearer). Distances are metres along the road ahead of the camera;
// lateral offsets are metres to the right of the lane's centre (negative: left). The road is drawn 10 m
// wide with edge lines at +-4.3 m.

#include "demo_scene.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace navee::demo {

struct DriveLight {
  double distance_m = 0.0;  // to the stop line; the signal head stands kSignalBeyondStopLineM past it
  double lateral_m = 0.0;
  LampState state = LampState::Off;
  bool hanging = true;      // over the road, else on a pole at the roadside
  bool horizontal = false;  // lamps side by side
};
inline constexpr double kSignalBeyondStopLineM = 8.0;

struct DriveObject {
  ObjectKind kind = ObjectKind::Pedestrian;
  double distance_m = 0.0;  // nearer than the bottom row of the frame (about 4.5 m) is drawn at that row
  double lateral_m = 0.0;
  View view = View::Side;   // Rear: a vehicle driving ahead
  bool facing_left = false;
  uint32_t look = 0;        // colours within the kind (fixed per object, so it looks the same frame to frame)
};

struct DriveSceneSpec {
  int width = 640, height = 360;
  int horizon = 170;
  Conditions conditions;
  uint64_t scenery_seed = 0;  // buildings on the horizon, rain and pixel noise
  double travelled_m = 0.0;   // distance driven so far: moves the centre-line dashes with the ground
  double bend_rad = 0.0;      // how far the road ahead turns (> 0: to the left); shifts the vanishing point
  std::optional<DriveLight> light;
  std::optional<double> crosswalk_m;  // a zebra crossing this far ahead (its near edge)
  std::vector<DriveObject> objects;
};

// Pixel layout of a drive frame; no randomness beyond the spec, so equal specs give equal scenes. The
// light's housing is drawn larger than its true size (10 px wide 60 m out, 36 px at the stop line), so
// that a camera-sized crop still shows which lamp is lit; objects keep to true perspective, somewhat
// enlarged (at least 28 px tall at 360 rows, cones 20), and are kept wholly inside the frame (their boxes too). Objects are
// drawn far to near: scene.objects holds them in that order (stable for equal distances).
Scene make_drive_scene(const DriveSceneSpec& spec);

}  // namespace navee::demo
