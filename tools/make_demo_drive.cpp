// navee-demo-drive: camera frames along a recorded drive, for the demo of the online runtime (`navee drive`),
// so that what the frames show agrees with the HD map the runtime reads its scene context from:
//   - a traffic light ahead while a traffic_light event (its stop line) lies within 60 m ahead on the route,
//     the housing larger the nearer it is; lamps cycle green -> yellow -> red by time, phased per light
//     (from the seed and the light) so that the drive reaches each stop line on green;
//   - one or two people at the kerb, and sometimes a cyclist, while a crosswalk lies within 30 m ahead (or
//     was passed less than 5 m ago), with its zebra on the road; which ones and where from the seed;
//   - a vehicle waiting side-on at the side road while an intersection lies 8 to 35 m ahead;
//   - on the open road, now and then a vehicle driving ahead in the lane (seen from behind), an animal at
//     the verge and traffic cones at the lane's edge (at seeded arc positions of the route);
//   - lighting and weather for the whole drive (--lighting, --weather; auto: drawn from the seed).
// The pose at each frame time is interpolated between trajectory rows and matched on the route with
// nav::RouteLookahead. Writes DIR/frames/drive-NNNN.png, DIR/frames.csv (the frames CSV of
// navee/runtime/drive_io.hpp: the light's housing as the traffic_light_state ROI, and every object's box
// as a ROI of each CODA object task, pedestrian, cyclist, vehicle and animal, as a detector hands on its
// boxes) and DIR/truth.jsonl (per frame: the labels per task, every ROI with its label and what it is,
// the conditions and the events behind them). Same seed, same bytes.

#include "demo_drive_scene.hpp"

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/nav/events.hpp>
#include <navee/nav/lookahead.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/projection.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/routing.hpp>
#include <navee/nav/trajectory.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace nav = navee::nav;
using navee::demo::LampState;
using navee::demo::Rng;

constexpr double kLightRangeM = 60.0;      // a signal's stop line this near ahead puts the light in view
constexpr double kCrosswalkAheadM = 30.0;  // people at a crosswalk this near ahead ...
constexpr double kCrosswalkBehindM = 5.0;  // ... or passed less than this far back
constexpr double kConeFarM = 40.0, kConeNearM = 4.0;
constexpr double kAnimalFarM = 45.0, kAnimalNearM = 6.0;
constexpr double kIntersectionFarM = 35.0, kIntersectionNearM = 8.0;
constexpr double kBendLookM = 12.0;        // the road's turn is read this far ahead
constexpr double kSceneryBlockM = 30.0;    // new buildings on the horizon every this many metres driven
// The signal cycle, in seconds.
constexpr double kGreenS = 7.0, kYellowS = 2.0, kRedS = 6.0;

struct Options {
  std::string map, projector_info, route, trajectory, out;
  std::string lighting = "auto", weather = "auto";
  double every = 0.5;
  uint64_t seed = 1;
  int width = 640, height = 360;
};

// A value in [0, 1) fixed by the seed, what it decides (salt) and which object (id).
double draw01(uint64_t seed, uint64_t salt, uint64_t id) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull ^ salt ^ id * 0xD1B54A32D192ED03ull);
  return rng.uniform();
}
constexpr uint64_t kSaltLight = 0x11, kSaltLightSide = 0x12, kSaltLightPhase = 0x13, kSaltPeople = 0x21,
                   kSaltPeopleSide = 0x22, kSaltPeopleKerb = 0x23, kSaltCones = 0x31, kSaltScenery = 0x41,
                   kSaltDaylight = 0x51, kSaltAnimals = 0x61, kSaltLeads = 0x71, kSaltCross = 0x81,
                   kSaltCyclist = 0x91, kSaltConditions = 0xa1;

struct Pose {
  double x = 0, y = 0, yaw = 0, speed = 0;
};

// Linear between the last row at or before t and the next one (yaw the short way round).
Pose pose_at(std::span<const nav::TrajectoryPoint> points, std::span<const double> speeds, double t) {
  const auto it = std::upper_bound(points.begin(), points.end(), t,
                                   [](double v, const nav::TrajectoryPoint& p) { return v < p.t_s; });
  const size_t i = it == points.begin() ? 0 : static_cast<size_t>(it - points.begin()) - 1;
  const nav::TrajectoryPoint& a = points[i];
  if (i + 1 == points.size() || points[i + 1].t_s <= a.t_s) return {a.x, a.y, a.yaw, speeds[i]};
  const nav::TrajectoryPoint& b = points[i + 1];
  const double f = std::clamp((t - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0);
  const double dyaw = std::remainder(b.yaw - a.yaw, 2 * std::numbers::pi);
  return {a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f, a.yaw + dyaw * f, speeds[i] + (speeds[i + 1] - speeds[i]) * f};
}

// Where the recorded drive is on the route at each trajectory row, to know when it reaches an arc position.
struct ArcTrack {
  std::vector<double> t, arc;
  // The first time the drive gets to arc_m (interpolated); nullopt when it never does.
  [[nodiscard]] std::optional<double> time_reaching(double arc_m) const {
    for (size_t i = 1; i < arc.size(); ++i)
      if (arc[i - 1] < arc_m && arc[i] >= arc_m)
        return t[i - 1] + (arc_m - arc[i - 1]) / (arc[i] - arc[i - 1]) * (t[i] - t[i - 1]);
    return std::nullopt;
  }
};

ArcTrack track_on_route(const nav::RouteLookahead& lookahead, std::span<const nav::TrajectoryPoint> points) {
  ArcTrack track;
  std::optional<double> previous;
  for (const nav::TrajectoryPoint& p : points) {
    const auto m = lookahead.match(p.x, p.y, p.yaw, previous);
    if (!m) continue;
    previous = m->arc_position_m;
    track.t.push_back(p.t_s);
    track.arc.push_back(m->arc_position_m);
  }
  return track;
}

// Which lamp a signal shows at time t. The cycle is set so that the drive reaches the stop line 1 to 5 s
// into green (where in it: the seed), which makes the approach show red, then green; a signal the drive
// never reaches runs from a seeded phase.
LampState signal_state(double t, std::optional<double> reached_at, double u) {
  const double cycle = kGreenS + kYellowS + kRedS;
  const double green_start = reached_at ? *reached_at - (1.0 + 4.0 * u) : -cycle * u;
  double c = std::fmod(t - green_start, cycle);
  if (c < 0) c += cycle;
  return c < kGreenS ? LampState::Green : c < kGreenS + kYellowS ? LampState::Yellow : LampState::Red;
}

// Things at seeded places along the route: cones at the lane's edge (about one every 35 m, 60 % of them
// there), animals at the verge (about one every 45 m, 60 % of them there).
struct RoadThing {
  double arc_m = 0, lateral_m = 0;
  navee::demo::DriveObject object;  // kind, look, facing
};

std::vector<RoadThing> place_things(double route_length_m, uint64_t seed, uint64_t salt, double first, double gap,
                                    double share, double kerb, double kerb_spread,
                                    std::initializer_list<navee::demo::ObjectKind> kinds) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull ^ salt);
  std::vector<RoadThing> things;
  for (double a = first + first * rng.uniform(); a < route_length_m; a += gap * (0.7 + 0.6 * rng.uniform())) {
    RoadThing thing;
    const bool present = rng.chance(share);
    const double side = rng.chance(0.5) ? -1.0 : 1.0;
    thing.arc_m = a;
    thing.lateral_m = side * (kerb + kerb_spread * rng.uniform());
    thing.object.kind = kinds.begin()[rng.between(0, static_cast<int>(kinds.size()) - 1)];
    thing.object.look = static_cast<uint32_t>(rng.next());
    thing.object.facing_left = rng.chance(0.5);
    if (present) things.push_back(thing);
  }
  return things;
}

// Stretches of the route with a vehicle driving ahead in the lane: [from, to) in arc metres, its kind and
// how far ahead it keeps.
struct LeadVehicle {
  double from_m = 0, to_m = 0, gap_m = 0;
  navee::demo::DriveObject object;
};

std::vector<LeadVehicle> place_leads(double route_length_m, uint64_t seed) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull ^ kSaltLeads);
  std::vector<LeadVehicle> leads;
  for (double a = 10.0 + 30.0 * rng.uniform(); a < route_length_m; a += 25.0 + 25.0 * rng.uniform()) {
    LeadVehicle l;
    l.from_m = a;
    l.to_m = a + 25.0 + 30.0 * rng.uniform();
    l.gap_m = 14.0 + 16.0 * rng.uniform();
    const double u = rng.uniform();
    l.object.kind = u < 0.6 ? navee::demo::ObjectKind::Car : u < 0.8 ? navee::demo::ObjectKind::Truck : navee::demo::ObjectKind::Bus;
    l.object.view = navee::demo::View::Rear;
    l.object.look = static_cast<uint32_t>(rng.next());
    leads.push_back(l);
    a = l.to_m;
  }
  return leads;
}

navee::demo::Lighting parse_lighting(const std::string& v, uint64_t seed) {
  if (v == "day") return navee::demo::Lighting::Day;
  if (v == "dusk") return navee::demo::Lighting::Dusk;
  if (v == "night") return navee::demo::Lighting::Night;
  if (v != "auto") navee::fail("--lighting '{}': expected day, dusk, night or auto", v);
  const double u = draw01(seed, kSaltConditions, 1);
  return u < 0.6 ? navee::demo::Lighting::Day : u < 0.8 ? navee::demo::Lighting::Dusk : navee::demo::Lighting::Night;
}

navee::demo::Weather parse_weather(const std::string& v, uint64_t seed) {
  if (v == "clear") return navee::demo::Weather::Clear;
  if (v == "rain") return navee::demo::Weather::Rain;
  if (v == "fog") return navee::demo::Weather::Fog;
  if (v != "auto") navee::fail("--weather '{}': expected clear, rain, fog or auto", v);
  const double u = draw01(seed, kSaltConditions, 2);
  return u < 0.6 ? navee::demo::Weather::Clear : u < 0.8 ? navee::demo::Weather::Rain : navee::demo::Weather::Fog;
}

std::string box_text(const navee::demo::Rect& r) { return fmt::format("{} {} {} {}", r.x, r.y, r.width, r.height); }

// Element ids as seeds (ids are positive in Lanelet2 maps; a negative one still gives a fixed value).
uint64_t id_key(int64_t id) { return static_cast<uint64_t>(id); }

constexpr const char* kObjectTasks[] = {"pedestrian", "cyclist", "vehicle", "animal"};

int run(const Options& o) {
  if (!(o.every > 0.0 && o.every <= 60.0)) navee::fail("--every {}: expected seconds in (0, 60]", o.every);
  if (o.width < 320 || o.width > 4096 || o.height < 180 || o.height > 4096)
    navee::fail("--width {} --height {}: expected 320..4096 by 180..4096 pixels", o.width, o.height);
  navee::demo::Conditions conditions;
  conditions.lighting = parse_lighting(o.lighting, o.seed);
  conditions.weather = parse_weather(o.weather, o.seed);
  conditions.brightness = 0.85 + 0.2 * draw01(o.seed, kSaltDaylight, 0);
  conditions.fog = conditions.weather == navee::demo::Weather::Fog ? 0.45 + 0.3 * draw01(o.seed, kSaltConditions, 3) : 0.0;
  const auto start = std::chrono::steady_clock::now();

  const std::vector<nav::TrajectoryPoint> points = nav::load_trajectory_csv(o.trajectory);
  if (points.empty()) navee::fail("{}: no poses", o.trajectory);
  const std::vector<double> speeds = nav::trajectory_speeds(points);
  nav::LoadOptions load;
  if (!o.projector_info.empty()) load.projector = nav::load_projector_info(o.projector_info);
  const nav::LaneletMap map = nav::load_file(o.map, load);
  const nav::RoutingGraph graph(map);
  const nav::Route route = graph.route_from_ids(nav::load_route_json(o.route).lanelets);
  const nav::RouteLookahead lookahead(map, route.lanelets);
  const ArcTrack track = track_on_route(lookahead, points);
  if (track.arc.empty())
    navee::fail("{}: none of the {} poses lies on the route of {} (lanelets {}..{}); wrong map or route?", o.trajectory,
                points.size(), o.route, route.lanelets.front(), route.lanelets.back());
  using navee::demo::ObjectKind;
  const double length = lookahead.length_m();
  const std::vector<RoadThing> cones =
      place_things(length, o.seed, kSaltCones, 10.0, 35.0, 0.6, 3.3, 0.6, {ObjectKind::Cone});
  const std::vector<RoadThing> animals =
      place_things(length, o.seed, kSaltAnimals, 20.0, 45.0, 0.6, 6.0, 2.0, {ObjectKind::Dog, ObjectKind::Deer, ObjectKind::Cow});
  const std::vector<LeadVehicle> leads = place_leads(length, o.seed);

  const double t0 = points.front().t_s, t_end = points.back().t_s;
  const double span_s = (t_end - t0) / o.every;
  if (span_s > 100000)
    navee::fail("--every {}: {:.0f} frames over {} s of drive, expected at most 100000", o.every, span_s, t_end - t0);
  const int frames = static_cast<int>(std::floor(span_s + 1e-9)) + 1;

  const fs::path out = o.out;
  fs::create_directories(out / "frames");
  navee::demo::DriveSceneSpec base;
  base.width = o.width;
  base.height = o.height;
  base.horizon = static_cast<int>(std::lround(o.height * 17.0 / 36.0));
  base.conditions = conditions;

  std::string csv = "t,image,camera,rois\n";
  std::string truth;
  std::map<std::string, int> light_states, kinds;
  int with_light = 0, with_people = 0, with_cone = 0, off_route = 0;
  std::optional<double> previous_arc;
  Pose last;
  double travelled = 0.0;
  for (int f = 0; f < frames; ++f) {
    // From the index, not by adding up steps, so that times print exactly (to the microsecond).
    const double t = std::round((t0 + f * o.every) * 1e6) / 1e6;
    const Pose pose = pose_at(points, speeds, t);
    if (f > 0) travelled += std::hypot(pose.x - last.x, pose.y - last.y);
    last = pose;

    navee::demo::DriveSceneSpec spec = base;
    spec.travelled_m = travelled;
    spec.scenery_seed = navee::demo::Rng(o.seed ^ kSaltScenery).next() ^
                        static_cast<uint64_t>(std::floor(travelled / kSceneryBlockM)) * 0x9E3779B97F4A7C15ull;
    std::vector<std::string> causes;
    const auto m = lookahead.match(pose.x, pose.y, pose.yaw, previous_arc);
    if (m) {
      const double arc = m->arc_position_m;
      previous_arc = arc;
      spec.bend_rad = std::remainder(lookahead.heading_at_arc(arc + kBendLookM) - pose.yaw, 2 * std::numbers::pi);
      // Sorted by distance from kCrosswalkBehindM back: the first light ahead, the first crosswalk ahead,
      // else the nearest one just passed, the first intersection ahead.
      const auto seen = lookahead.upcoming(arc - kCrosswalkBehindM, pose.speed, kLightRangeM + kCrosswalkBehindM);
      std::optional<nav::UpcomingEvent> light, crosswalk_ahead, crosswalk_behind, junction;
      for (const nav::UpcomingEvent& u : seen) {
        const double d = u.distance_m - kCrosswalkBehindM;
        if (u.event.kind == nav::EventKind::traffic_light && d >= 0 && !light) light = u;
        if (u.event.kind == nav::EventKind::crosswalk && d >= 0 && d <= kCrosswalkAheadM && !crosswalk_ahead)
          crosswalk_ahead = u;
        if (u.event.kind == nav::EventKind::crosswalk && d < 0) crosswalk_behind = u;
        if (u.event.kind == nav::EventKind::intersection && d >= kIntersectionNearM && d <= kIntersectionFarM && !junction)
          junction = u;
      }
      if (light) {
        const nav::RouteEvent& e = light->event;
        const double d = light->distance_m - kCrosswalkBehindM;
        // Which light it is: its regulatory element and where on the route (a route may pass one twice).
        const uint64_t key =
            id_key(e.element_id) * 1000003ull + static_cast<uint64_t>(std::lround(e.arc_position_m * 10.0));
        navee::demo::DriveLight l;
        l.distance_m = d;
        l.hanging = draw01(o.seed, kSaltLight, key) < 0.6;
        l.horizontal = l.hanging && draw01(o.seed, kSaltLight, key + 1) < 0.4;
        const double u = draw01(o.seed, kSaltLightSide, key);
        l.lateral_m = l.hanging ? -0.5 + 3.0 * u : (u < 0.5 ? -1.0 : 1.0) * (5.8 + 1.2 * u);
        l.state = signal_state(t, track.time_reaching(e.arc_position_m), draw01(o.seed, kSaltLightPhase, key));
        spec.light = l;
        causes.push_back(fmt::format("traffic_light {:.1f} m", d));
      }
      const std::optional<nav::UpcomingEvent>& crosswalk = crosswalk_ahead ? crosswalk_ahead : crosswalk_behind;
      if (crosswalk) {
        const nav::RouteEvent& e = crosswalk->event;
        const double d = crosswalk->distance_m - kCrosswalkBehindM;
        const uint64_t key = id_key(e.element_id);
        const int people = draw01(o.seed, kSaltPeople, key) < 0.5 ? 1 : 2;
        const double side = draw01(o.seed, kSaltPeopleSide, key) < 0.5 ? -1.0 : 1.0;
        if (d > 0) spec.crosswalk_m = d;
        for (int k = 0; k < people; ++k) {
          // At the kerb by the middle of the crossing (its entry plus 2 m); two people on either side.
          const double kerb = 5.6 + 0.8 * draw01(o.seed, kSaltPeopleKerb, key * 2 + static_cast<uint64_t>(k));
          navee::demo::DriveObject person;
          person.distance_m = d + 2.0;
          person.lateral_m = (k == 0 ? side : -side) * kerb;
          person.look = static_cast<uint32_t>(key * 2 + static_cast<uint64_t>(k));
          spec.objects.push_back(person);
        }
        // Half of the crossings also have a cyclist waiting a few metres beyond them, on the first side.
        if (draw01(o.seed, kSaltCyclist, key) < 0.5) {
          navee::demo::DriveObject rider;
          rider.kind = ObjectKind::Cyclist;
          rider.distance_m = d + 6.0;
          rider.lateral_m = side * 6.6;
          rider.facing_left = side > 0;
          rider.look = static_cast<uint32_t>(key);
          spec.objects.push_back(rider);
        }
        causes.push_back(fmt::format("crosswalk {:.1f} m", d));
      }
      if (junction) {
        const nav::RouteEvent& e = junction->event;
        const double d = junction->distance_m - kCrosswalkBehindM;
        const uint64_t key = id_key(e.element_id);
        navee::demo::DriveObject waiting;
        const double u = draw01(o.seed, kSaltCross, key);
        waiting.kind = u < 0.7 ? ObjectKind::Car : u < 0.85 ? ObjectKind::Truck : ObjectKind::Bus;
        waiting.distance_m = d + 4.0;
        const double side = draw01(o.seed, kSaltCross, key + 1) < 0.5 ? -1.0 : 1.0;
        waiting.lateral_m = side * 9.0;
        waiting.facing_left = side > 0;  // facing the road it is about to enter
        waiting.look = static_cast<uint32_t>(key);
        spec.objects.push_back(waiting);
        causes.push_back(fmt::format("intersection {:.1f} m", d));
      }
      for (const LeadVehicle& l : leads)
        if (arc >= l.from_m && arc < l.to_m) {
          navee::demo::DriveObject v = l.object;
          // It keeps about its gap, easing in and out a little.
          v.distance_m = l.gap_m + 3.0 * std::sin((arc - l.from_m) / 9.0);
          spec.objects.push_back(v);
        }
      for (const RoadThing& a : animals) {
        const double d = a.arc_m - arc;
        if (d >= kAnimalNearM && d <= kAnimalFarM && !crosswalk) {
          navee::demo::DriveObject animal = a.object;
          animal.distance_m = d;
          animal.lateral_m = a.lateral_m;
          spec.objects.push_back(animal);
          break;
        }
      }
      if (!crosswalk) {
        for (const RoadThing& c : cones) {
          const double d = c.arc_m - arc;
          if (d >= kConeNearM && d <= kConeFarM) {
            navee::demo::DriveObject cone = c.object;
            cone.distance_m = d;
            cone.lateral_m = c.lateral_m;
            spec.objects.push_back(cone);
            break;
          }
        }
      }
    } else {
      ++off_route;
    }

    const navee::demo::Scene scene = navee::demo::make_drive_scene(spec);
    const std::string image = fmt::format("frames/drive-{:04d}.png", f);
    navee::write_png(out / image, navee::demo::render_scene(scene));

    // ROIs: the light, then every object for each object task (objects far to near, as drawn).
    std::vector<std::string> rois;
    nlohmann::ordered_json labels = nlohmann::ordered_json::object(), roi_truth = nlohmann::ordered_json::array();
    const auto add_roi = [&](const std::string& task, const navee::demo::Rect& box, const std::string& label,
                             std::string_view kind) {
      rois.push_back(task + "=" + box_text(box));
      roi_truth.push_back(
          {{"task", task}, {"box", {box.x, box.y, box.width, box.height}}, {"label", label}, {"kind", std::string(kind)}});
    };
    if (!scene.lights.empty()) {
      const std::string state(navee::demo::lamp_label(scene.lights.front().state));
      add_roi("traffic_light_state", scene.lights.front().housing, state, "traffic_light");
      labels["traffic_light_state"] = state;
      ++with_light;
      ++light_states[state];
    }
    bool any[4] = {false, false, false, false};
    for (const navee::demo::SceneObject& obj : scene.objects) {
      ++kinds[std::string(navee::demo::kind_name(obj.kind))];
      const std::string_view own = navee::demo::category_task(navee::demo::category_of(obj.kind));
      for (size_t k = 0; k < 4; ++k) {
        const bool yes = own == kObjectTasks[k];
        any[k] = any[k] || yes;
        add_roi(kObjectTasks[k], obj.box, yes ? "yes" : "no", navee::demo::kind_name(obj.kind));
      }
    }
    for (size_t k = 0; k < 4; ++k) labels[kObjectTasks[k]] = any[k] ? "yes" : "no";
    labels["waymo_person"] = any[0] || any[1] ? "yes" : "no";
    labels["waymo_vehicle"] = any[2] ? "yes" : "no";
    with_people += any[0] ? 1 : 0;
    with_cone += std::any_of(scene.objects.begin(), scene.objects.end(),
                             [](const navee::demo::SceneObject& x) { return x.kind == ObjectKind::Cone; })
                     ? 1
                     : 0;

    std::string roi_text;
    for (const std::string& r : rois) roi_text += (roi_text.empty() ? "" : ";") + r;
    csv += fmt::format("{},{},front,{}\n", t, image, roi_text);
    nlohmann::ordered_json line;
    line["t"] = t;
    line["image"] = image;
    line["labels"] = std::move(labels);
    line["rois"] = std::move(roi_truth);
    line["conditions"] = {{"lighting", std::string(navee::demo::lighting_name(conditions.lighting))},
                          {"weather", std::string(navee::demo::weather_name(conditions.weather))}};
    std::string event;
    for (const std::string& c : causes) event += (event.empty() ? "" : ", ") + c;
    line["event"] = !m ? "off_route" : event.empty() ? "none" : event;
    truth += line.dump() + "\n";
  }
  navee::write_text_file_atomically(out / "frames.csv", csv);
  navee::write_text_file_atomically(out / "truth.jsonl", truth);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string states, objects;
  for (const auto& [state, n] : light_states) states += fmt::format("{}{} {}", states.empty() ? "" : ", ", state, n);
  for (const auto& [kind, n] : kinds) objects += fmt::format("{}{} {}", objects.empty() ? "" : ", ", kind, n);
  std::fprintf(stderr,
               "navee-demo-drive: wrote %d frames (%dx%d PNG, every %g s over %g s, %s, %s) to %s in %.1f s: %d with a "
               "traffic light (%s), %d with pedestrians, %d with a cone, %d off the route; objects seen: %s\n",
               frames, o.width, o.height, o.every, t_end - t0,
               std::string(navee::demo::lighting_name(conditions.lighting)).c_str(),
               std::string(navee::demo::weather_name(conditions.weather)).c_str(), out.string().c_str(), seconds,
               with_light, states.empty() ? "none" : states.c_str(), with_people, with_cone, off_route,
               objects.empty() ? "none" : objects.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write camera frames (PNG) along a recorded drive, with traffic lights, people, vehicles and animals "
               "where the map and the seed put them, and a frames CSV for `navee drive`"};
  Options o;
  app.add_option("--map", o.map, "Lanelet2 / Autoware OSM map")->required()->check(CLI::ExistingFile);
  app.add_option("--projector-info", o.projector_info, "Autoware map_projector_info.yaml")->check(CLI::ExistingFile);
  app.add_option("--route", o.route, "route JSON ({\"lanelets\": [...]}, as `navee nav route` prints)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--trajectory", o.trajectory, "drive CSV with a header row t,x,y,yaw[,speed]")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out,-o", o.out, "output folder (frames/*.png, frames.csv, truth.jsonl)")->required();
  app.add_option("--every", o.every, "seconds between frames")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  app.add_option("--width", o.width, "frame width in pixels")->capture_default_str();
  app.add_option("--height", o.height, "frame height in pixels")->capture_default_str();
  app.add_option("--lighting", o.lighting, "day, dusk, night, or auto (drawn from the seed)")->capture_default_str();
  app.add_option("--weather", o.weather, "clear, rain, fog, or auto (drawn from the seed)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-demo-drive: error: %s\n", e.what());
    return 1;
  } catch (const fs::filesystem_error& e) {
    std::fprintf(stderr, "navee-demo-drive: error: %s\n", e.what());
    return 1;
  }
}
