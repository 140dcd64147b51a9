// navee-demo-drive: camera frames along a recorded drive, for the demo of the online runtime (`navee drive`),
// so that what the frames show agrees with the HD map the runtime reads its scene context from:
//   - a traffic light ahead while a traffic_light event (its stop line) lies within 60 m ahead on the route,
//     the housing larger the nearer it is; lamps cycle green -> yellow -> red by time, phased per light
//     (from the seed and the light) so that the drive reaches each stop line on green;
//   - one or two people at the kerb while a crosswalk lies within 30 m ahead (or was passed less than 5 m
//     ago), which ones and where from the seed and the crosswalk;
//   - otherwise an open road, now and then with a traffic cone at the lane's edge (cones sit at seeded arc
//     positions of the route and are shown 4 to 40 m ahead, in frames without people).
// The pose at each frame time is interpolated between trajectory rows and matched on the route with
// nav::RouteLookahead. Writes DIR/frames/drive-NNNN.png, DIR/frames.csv (the frames CSV of
// navee/runtime/drive_io.hpp, with the light's housing as the traffic_light_state ROI and each person, or
// else the cone, as a pedestrian ROI: the "no" object of the pedestrian task, as navee-demo-scenes does)
// and DIR/truth.jsonl (per frame: the labels drawn and the events behind them). Same seed, same bytes.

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
constexpr double kBendLookM = 12.0;        // the road's turn is read this far ahead
constexpr double kSceneryBlockM = 30.0;    // new buildings on the horizon every this many metres driven
// The signal cycle, in seconds.
constexpr double kGreenS = 7.0, kYellowS = 2.0, kRedS = 6.0;

struct Options {
  std::string map, projector_info, route, trajectory, out;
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
                   kSaltDaylight = 0x51;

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

struct RoadCone {
  double arc_m = 0, lateral_m = 0;
};

// Cones at seeded places along the route, at the lane's edge, about one every 35 m of which 60 % are there.
std::vector<RoadCone> place_cones(double route_length_m, uint64_t seed) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull ^ kSaltCones);
  std::vector<RoadCone> cones;
  for (double a = 10.0 + 15.0 * rng.uniform(); a < route_length_m; a += 25.0 + 20.0 * rng.uniform()) {
    const bool present = rng.chance(0.6);
    const double side = rng.chance(0.5) ? -1.0 : 1.0;
    const double lateral = side * (3.3 + 0.6 * rng.uniform());
    if (present) cones.push_back({a, lateral});
  }
  return cones;
}

std::string box_text(const navee::demo::Rect& r) { return fmt::format("{} {} {} {}", r.x, r.y, r.width, r.height); }

// Element ids as seeds (ids are positive in Lanelet2 maps; a negative one still gives a fixed value).
uint64_t id_key(int64_t id) { return static_cast<uint64_t>(id); }

int run(const Options& o) {
  if (!(o.every > 0.0 && o.every <= 60.0)) navee::fail("--every {}: expected seconds in (0, 60]", o.every);
  if (o.width < 320 || o.width > 4096 || o.height < 180 || o.height > 4096)
    navee::fail("--width {} --height {}: expected 320..4096 by 180..4096 pixels", o.width, o.height);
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
  const std::vector<RoadCone> cones = place_cones(lookahead.length_m(), o.seed);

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
  base.conditions.brightness = 0.85 + 0.2 * draw01(o.seed, kSaltDaylight, 0);

  std::string csv = "t,image,camera,rois\n";
  std::string truth;
  std::map<std::string, int> light_states;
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
      // else the nearest one just passed.
      const auto seen = lookahead.upcoming(arc - kCrosswalkBehindM, pose.speed, kLightRangeM + kCrosswalkBehindM);
      std::optional<nav::UpcomingEvent> light, crosswalk_ahead, crosswalk_behind;
      for (const nav::UpcomingEvent& u : seen) {
        const double d = u.distance_m - kCrosswalkBehindM;
        if (u.event.kind == nav::EventKind::traffic_light && d >= 0 && !light) light = u;
        if (u.event.kind == nav::EventKind::crosswalk && d >= 0 && d <= kCrosswalkAheadM && !crosswalk_ahead)
          crosswalk_ahead = u;
        if (u.event.kind == nav::EventKind::crosswalk && d < 0) crosswalk_behind = u;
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
        for (int k = 0; k < people; ++k) {
          // At the kerb by the middle of the crossing (its entry plus 2 m); two people on either side.
          const double kerb = 5.6 + 0.8 * draw01(o.seed, kSaltPeopleKerb, key * 2 + static_cast<uint64_t>(k));
          navee::demo::DriveObject person;
          person.distance_m = d + 2.0;
          person.lateral_m = (k == 0 ? side : -side) * kerb;
          spec.objects.push_back(person);
        }
        causes.push_back(fmt::format("crosswalk {:.1f} m", d));
      }
      if (spec.objects.empty()) {
        for (const RoadCone& c : cones) {
          const double d = c.arc_m - arc;
          if (d >= kConeNearM && d <= kConeFarM) {
            navee::demo::DriveObject cone;
            cone.kind = navee::demo::ObjectKind::Cone;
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

    std::vector<std::string> rois;
    nlohmann::ordered_json labels = nlohmann::ordered_json::object();
    if (!scene.lights.empty()) {
      const std::string state(navee::demo::lamp_label(scene.lights.front().state));
      rois.push_back("traffic_light_state=" + box_text(scene.lights.front().housing));
      labels["traffic_light_state"] = state;
      ++with_light;
      ++light_states[state];
    }
    bool people = false, cone = false;
    for (const navee::demo::SceneObject& obj : scene.objects) {
      rois.push_back("pedestrian=" + box_text(obj.box));
      people = people || obj.kind == navee::demo::ObjectKind::Pedestrian;
      cone = cone || obj.kind == navee::demo::ObjectKind::Cone;
    }
    labels["pedestrian"] = people ? "yes" : "no";
    with_people += people ? 1 : 0;
    with_cone += cone ? 1 : 0;

    std::string roi_text;
    for (const std::string& r : rois) roi_text += (roi_text.empty() ? "" : ";") + r;
    csv += fmt::format("{},{},front,{}\n", t, image, roi_text);
    nlohmann::ordered_json line;
    line["t"] = t;
    line["image"] = image;
    line["labels"] = std::move(labels);
    std::string event;
    for (const std::string& c : causes) event += (event.empty() ? "" : ", ") + c;
    line["event"] = !m ? "off_route" : event.empty() ? "none" : event;
    truth += line.dump() + "\n";
  }
  navee::write_text_file_atomically(out / "frames.csv", csv);
  navee::write_text_file_atomically(out / "truth.jsonl", truth);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string states;
  for (const auto& [state, n] : light_states) states += fmt::format("{}{} {}", states.empty() ? "" : ", ", state, n);
  std::fprintf(stderr,
               "navee-demo-drive: wrote %d frames (%dx%d PNG, every %g s over %g s) to %s in %.1f s: %d with a traffic "
               "light (%s), %d with pedestrians, %d with a cone, %d off the route\n",
               frames, o.width, o.height, o.every, t_end - t0, out.string().c_str(), seconds, with_light,
               states.empty() ? "none" : states.c_str(), with_people, with_cone, off_route);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write camera frames (PNG) along a recorded drive, with traffic lights and people where the map has "
               "them, and a frames CSV for `navee drive`"};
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
