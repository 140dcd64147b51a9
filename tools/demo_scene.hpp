#pragma once
// Synthetic driving frames for the demo and the embedded model's training data (navee-demo-scenes,
// navee-demo-drive, demo_generate.hpp): a road in perspective under a sky with buildings, lane markings and
// sometimes a zebra crossing; traffic lights (a dark housing with three lamps, at most one lit, vertical or
// horizontal); road users and animals (pedestrians, cyclists, cars, trucks, buses, dogs, deer, cows) and
// distractors (traffic cones, bins, barriers); lighting (day, dusk, night), weather (rain, fog), sensor
// noise, blur and occluders in front of objects.
// Simple on purpose, but every class has its own silhouette and colours, so that a small model that sees
// an object's crop at 64-96 pixels can tell them apart; what matters is real pixels with exact boxes.

#include <navee/core/image.hpp>

#include <cstdint>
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
bool operator==(const Rect& a, const Rect& b);

struct TrafficLight {
  Rect housing;             // the labelled box: exactly the housing's pixels (a lit lamp's glow adds 1-2 px)
  LampState state = LampState::Off;
  bool hanging = false;     // over the road, on a wire from above (vertical) or a mast arm (horizontal);
                            // otherwise on a pole from the ground
  bool horizontal = false;  // lamps side by side, red on the left; else stacked, red on top
  float far = 0;            // 0 at the camera .. 1 at the horizon: how much fog dims it
};

enum class ObjectKind { Pedestrian, Cyclist, Car, Truck, Bus, Dog, Deer, Cow, Cone, Bin, Barrier };
// What the object tasks ask about: Other is a distractor, "no" for every object task.
enum class Category { Pedestrian, Cyclist, Vehicle, Animal, Other };
Category category_of(ObjectKind k);
std::string_view kind_name(ObjectKind k);     // "pedestrian", "car", "dog", "cone", ...
std::string_view category_task(Category c);  // the object task's id: "pedestrian", "cyclist", "vehicle",
                                             // "animal"; "" for Other

// Side: seen from the side, facing left or right (every kind). Rear: seen from behind, as a vehicle driving
// ahead in the lane (cars, trucks and buses only; other kinds are always drawn from the side).
enum class View { Side, Rear };

// Size of a kind in metres (its box: whole extent), the ratio the renderer draws it at.
struct ObjectSize {
  double width_m = 0, height_m = 0;
};
ObjectSize object_size(ObjectKind k, View v);

struct SceneObject {
  ObjectKind kind = ObjectKind::Cone;
  Rect box;                  // the whole object: every pixel drawn for it lies inside and it meets each side
  View view = View::Side;
  bool facing_left = false;  // side view: which way it faces
  uint32_t look = 0;         // colours and proportions within the kind (clothing, paint, coat)
  float far = 0;             // 0 at the camera .. 1 at the horizon: fog, and headlights at night
  // An occluder in front: a hedge from below (side 0) or a post at the left (1) or right (2) edge, covering
  // this share of the box's height (hedge) or width (post). Drawn, but the box stays the whole object.
  float occluded = 0;
  int occluder_side = 0;
};

enum class Lighting { Day, Dusk, Night };
enum class Weather { Clear, Rain, Fog };
std::string_view lighting_name(Lighting l);  // day | dusk | night
std::string_view weather_name(Weather w);    // clear | rain | fog

struct Conditions {
  Lighting lighting = Lighting::Day;
  Weather weather = Weather::Clear;
  double brightness = 1.0;  // exposure within the lighting (0.7 .. 1.1)
  double fog = 0.0;         // Fog: the share of fog colour at the horizon (0.4 .. 0.85)
  double noise = 3.0;       // sensor noise amplitude in levels
  bool blur = false;        // a 3x3 blur over the frame (defocus, motion)
};

struct Scene {
  int width = 640, height = 360;
  int horizon = 170;          // y of the vanishing point
  int vanishing_x = 320;
  double dash_phase = 0.0;    // where the centre-line dashes start
  uint64_t texture_seed = 0;  // buildings on the horizon, rain streaks and pixel noise
  Conditions conditions;
  int crosswalk_y = -1;       // a zebra crossing's near edge at this row (its far edge higher up); -1: none
  std::vector<TrafficLight> lights;
  std::vector<SceneObject> objects;  // drawn in this order (callers sort them far to near)
};

// The ground camera of the renderer: a ground row at depth t (0 at the horizon, 1 at the bottom row) is
// `px_per_m(t)` pixels per metre across (the road's half-width is 5 m), and lies at y = horizon + t * span.
double ground_px_per_m(const Scene& s, double t);
double ground_t(const Scene& s, int y);  // the depth of row y (clamped to [0, 1])

ImageRGB8 render_scene(const Scene& scene);

}  // namespace navee::demo
