// generate_frame: balanced, labelled frames from (seed, index) (see demo_generate.hpp).

#include "demo_generate.hpp"

#include <navee/core/error.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace navee::demo {
namespace {

// A permutation of 0..3 fixed by the seed, the block of 4 frames and what it deals out (salt).
std::array<int, 4> block_permutation(uint64_t seed, uint64_t block, uint64_t salt) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull ^ block * 0xD1B54A32D192ED03ull ^ salt);
  std::array<int, 4> p = {0, 1, 2, 3};
  for (int i = 3; i > 0; --i) std::swap(p[static_cast<size_t>(i)], p[static_cast<size_t>(rng.between(0, i))]);
  return p;
}

constexpr uint64_t kSaltLamps = 0x1a, kSaltPresence = 0x2b, kSaltLightCount = 0x3c, kSaltLayout = 0x4d;

template <typename T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<size_t>(rng.between(0, static_cast<int>(i - 1)))]);
}

int area_of_overlap(const Rect& a, const Rect& b) {
  const int w = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const int h = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  return w > 0 && h > 0 ? w * h : 0;
}

Conditions draw_conditions(Rng& rng, bool vary) {
  Conditions c;
  if (!vary) {
    c.brightness = 0.85 + 0.2 * rng.uniform();
    return c;
  }
  const double l = rng.uniform(), w = rng.uniform();
  c.lighting = l < 0.55 ? Lighting::Day : l < 0.75 ? Lighting::Dusk : Lighting::Night;
  c.weather = w < 0.6 ? Weather::Clear : w < 0.8 ? Weather::Rain : Weather::Fog;
  c.brightness = 0.75 + 0.35 * rng.uniform();
  c.fog = c.weather == Weather::Fog ? 0.4 + 0.4 * rng.uniform() : 0.0;
  c.noise = 2.0 + 7.0 * rng.uniform();
  c.blur = rng.chance(0.2);
  return c;
}

// Lights in distinct thirds of the sky, so that no two overlap; near ones large, far ones small.
void place_lights(Scene& s, Rng& rng, const std::vector<LampState>& states) {
  std::array<int, 3> thirds = {0, 1, 2};
  for (int i = 2; i > 0; --i) std::swap(thirds[static_cast<size_t>(i)], thirds[static_cast<size_t>(rng.between(0, i))]);
  const double k = s.width / 640.0;
  const int band = s.width / 3;
  for (size_t i = 0; i < states.size() && i < thirds.size(); ++i) {
    TrafficLight light;
    light.state = states[i];
    light.horizontal = rng.chance(0.35);
    const bool far = rng.chance(0.4);
    const int across = static_cast<int>(std::lround((far ? rng.between(8, 14) : rng.between(15, 34)) * k));
    const int along = static_cast<int>(std::lround(across * 2.7));
    const int w = light.horizontal ? along : across, h = light.horizontal ? across : along;
    const int x0 = thirds[i] * band + 12;
    light.housing = {rng.between(x0, std::max(x0, x0 + band - 24 - w)), rng.between(8, std::max(8, s.horizon - h - 8)), w, h};
    light.hanging = thirds[i] == 1 || rng.chance(0.3);
    light.far = static_cast<float>(std::clamp(1.0 - across / (40.0 * k), 0.0, 1.0));
    s.lights.push_back(light);
  }
}

struct Placement {
  ObjectKind kind;
  View view;
  double min_height_px;  // at 360 rows; scaled to the frame
};

// Puts an object on the ground at a random depth and column where it overlaps the others by at most a
// tenth of the smaller box; false when 40 tries find no such place.
bool place_object(Scene& s, Rng& rng, const Placement& what, bool occlusion) {
  const ObjectSize size = object_size(what.kind, what.view);
  const int span = s.height - s.horizon;
  const double hk = s.height / 360.0;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const double enlarge = 1.0 + 0.25 * rng.uniform();
    // Depth range: at least min_height_px tall, at most 55% of the frame wide and 80% of it high.
    const double per_t = size.height_m * ground_px_per_m(s, 1.0) * enlarge;  // height in px at t = 1
    const double t_lo = std::min(1.0, what.min_height_px * hk / per_t);
    const double t_hi = std::min({1.0, 0.55 * s.width / (per_t * size.width_m / size.height_m), 0.8 * s.height / per_t});
    if (t_hi < t_lo) return false;
    const double t = t_lo + (t_hi - t_lo) * rng.uniform();
    const int h = std::max(8, static_cast<int>(std::lround(per_t * t)));
    const int w = std::max(4, static_cast<int>(std::lround(h * size.width_m / size.height_m)));
    const int bottom = std::min(s.height - 2, s.horizon + static_cast<int>(std::lround(t * span)));
    if (bottom - h < 2 || w > s.width - 4) continue;
    SceneObject o;
    o.kind = what.kind;
    o.view = what.view;
    o.box = {rng.between(2, s.width - w - 2), bottom - h, w, h};
    o.facing_left = rng.chance(0.5);
    o.look = static_cast<uint32_t>(rng.next());
    o.far = static_cast<float>(1.0 - t);
    bool clear = true;
    for (const SceneObject& other : s.objects) {
      const int smaller = std::min(o.box.width * o.box.height, other.box.width * other.box.height);
      if (area_of_overlap(o.box, other.box) * 10 > smaller) clear = false;
    }
    for (const TrafficLight& l : s.lights)
      if (area_of_overlap(o.box, l.housing) > 0) clear = false;
    if (!clear) continue;
    if (occlusion && rng.chance(0.15)) {
      o.occluded = static_cast<float>(0.15 + 0.2 * rng.uniform());
      o.occluder_side = rng.between(0, 2);
    }
    s.objects.push_back(o);
    return true;
  }
  return false;
}

ObjectKind one_of(Rng& rng, std::initializer_list<ObjectKind> kinds) {
  return kinds.begin()[rng.between(0, static_cast<int>(kinds.size()) - 1)];
}

constexpr std::array<Category, 4> kObjectCategories = {Category::Pedestrian, Category::Cyclist, Category::Vehicle,
                                                       Category::Animal};

}  // namespace

const std::vector<std::string>& generated_tasks() {
  static const std::vector<std::string> tasks = {"traffic_light_state", "pedestrian",   "cyclist",      "vehicle",
                                                 "animal",              "waymo_person", "waymo_vehicle"};
  return tasks;
}

std::vector<LabelledRecord> scene_records(const Scene& s, Rng& rng, bool all_negatives) {
  std::vector<LabelledRecord> out;
  for (size_t i = 0; i < s.lights.size(); ++i)
    out.push_back({"traffic_light_state", std::string(lamp_label(s.lights[i].state)), s.lights[i].housing,
                   "light-" + std::to_string(i + 1)});
  const auto object_id = [](size_t i) { return "object-" + std::to_string(i + 1); };
  for (const Category c : kObjectCategories) {
    const std::string task(category_task(c));
    std::vector<size_t> others;
    size_t yes = 0;
    for (size_t i = 0; i < s.objects.size(); ++i) {
      if (category_of(s.objects[i].kind) == c) {
        out.push_back({task, "yes", s.objects[i].box, object_id(i)});
        ++yes;
      } else {
        others.push_back(i);
      }
    }
    shuffle(others, rng);
    const size_t no = all_negatives ? others.size() : std::min(yes, others.size());
    std::vector<size_t> chosen(others.begin(), others.begin() + static_cast<std::ptrdiff_t>(no));
    std::sort(chosen.begin(), chosen.end());
    for (const size_t i : chosen) out.push_back({task, "no", s.objects[i].box, object_id(i)});
  }
  bool person = false, vehicle = false;
  for (const SceneObject& o : s.objects) {
    const Category c = category_of(o.kind);
    person = person || c == Category::Pedestrian || c == Category::Cyclist;
    vehicle = vehicle || c == Category::Vehicle;
  }
  out.push_back({"waymo_person", person ? "yes" : "no", std::nullopt, "frame"});
  out.push_back({"waymo_vehicle", vehicle ? "yes" : "no", std::nullopt, "frame"});
  return out;
}

GeneratedFrame generate_frame(uint64_t seed, uint64_t index, const GenerateOptions& options) {
  if (options.width < 320 || options.width > 4096 || options.height < 180 || options.height > 4096)
    fail("generate_frame: {} x {} pixels: expected 320..4096 by 180..4096", options.width, options.height);
  const uint64_t block = index / 4;
  const auto slot = static_cast<size_t>(index % 4);
  const int first_lamp = block_permutation(seed, block, kSaltLamps)[slot];
  const int presence = block_permutation(seed, block, kSaltPresence)[slot];
  // Every frame of a block has the same number of lights, so that each light slot sees all four states.
  Rng block_rng(seed * 0xD1B54A32D192ED03ull ^ block * 0x9E3779B97F4A7C15ull ^ kSaltLightCount);
  const int lights = block_rng.chance(0.1) ? 0 : block_rng.between(1, 3);
  std::vector<LampState> states;
  for (int i = 0; i < lights; ++i) states.push_back(static_cast<LampState>((first_lamp + i) % 4));

  Rng rng(seed * 0x9E3779B97F4A7C15ull ^ index * 0xD1B54A32D192ED03ull ^ kSaltLayout);
  GeneratedFrame f;
  Scene& s = f.scene;
  s.width = options.width;
  s.height = options.height;
  s.horizon = static_cast<int>(std::lround(options.height * rng.between(160, 185) / 360.0));
  s.vanishing_x = static_cast<int>(std::lround(options.width * rng.between(280, 360) / 640.0));
  s.dash_phase = rng.uniform();
  s.texture_seed = rng.next();
  s.conditions = draw_conditions(rng, options.conditions);
  if (rng.chance(0.3)) s.crosswalk_y = rng.between(s.horizon + (s.height - s.horizon) / 4, s.height - 20);
  place_lights(s, rng, states);

  // Road users first, so that the frame-level labels dealt out above are what the frame shows; then
  // animals and distractors, at least as many distractors as any category has objects (the "no" records).
  std::vector<Placement> wanted;
  std::array<int, 5> per_category{};
  const auto want = [&](ObjectKind k, View v, double min_px) {
    wanted.push_back({k, v, min_px});
    ++per_category[static_cast<size_t>(category_of(k))];
  };
  if (presence & 1)
    for (int i = rng.between(1, 3); i > 0; --i)
      rng.chance(0.5) ? want(ObjectKind::Pedestrian, View::Side, 28) : want(ObjectKind::Cyclist, View::Side, 28);
  if (presence & 2)
    for (int i = rng.between(1, 2); i > 0; --i) {
      const double u = rng.uniform();
      want(u < 0.5 ? ObjectKind::Car : u < 0.75 ? ObjectKind::Truck : ObjectKind::Bus,
           rng.chance(0.5) ? View::Rear : View::Side, 26);
    }
  if (rng.chance(0.6))
    for (int i = rng.between(1, 2); i > 0; --i) want(one_of(rng, {ObjectKind::Dog, ObjectKind::Deer, ObjectKind::Cow}), View::Side, 26);
  const int distractors = std::max(2, *std::max_element(per_category.begin(), per_category.begin() + 4)) + rng.between(0, 1);
  for (int i = 0; i < distractors; ++i)
    want(one_of(rng, {ObjectKind::Cone, ObjectKind::Bin, ObjectKind::Barrier}), View::Side, 22);
  for (const Placement& p : wanted) place_object(s, rng, p, options.conditions);
  // Far to near: nearer objects are drawn over farther ones.
  std::stable_sort(s.objects.begin(), s.objects.end(), [](const SceneObject& a, const SceneObject& b) {
    return a.box.y + a.box.height < b.box.y + b.box.height;
  });

  f.image = render_scene(s);
  f.records = scene_records(s, rng, options.all_negatives);
  return f;
}

}  // namespace navee::demo
