// navee-demo-scenes: a small labelled driving set made at demo time, so that `navee profile`, `select`
// and `report` run end to end without a dataset download: N synthetic frames (PNG) and DIR/manifest.jsonl
// in navee's manifest format, with
//   - one `traffic_light_state` record per traffic light: its housing's box and which lamp is lit
//     (red | yellow | green | off), the Bosch task of config/tasks/bosch.yaml;
//   - one `waymo_person` record per frame: is there a person in the frame (yes | no), no box, the
//     frame-level presence task of config/tasks/waymo.yaml;
//   - one `pedestrian` record per frame, CODA's object task (config/tasks/coda.yaml crops to the box):
//     `yes` with the pedestrian's box where the frame has one, else `no` with the box of a traffic cone
//     (CODA's negatives are the other objects of the same scenes). The scene contexts that ask about
//     pedestrians (crosswalk, intersection) name this task, not waymo_person.
// Labels are balanced over the set (each lamp state as often as the others, to within one; half of the
// frames with a person) and splits are left to the loader (by id hash). The layout and labels come from
// a platform-independent generator, so a seed gives the same manifest everywhere; pixels are computed in
// double precision and could differ by a level where two libm builds round hypot differently.

#include "demo_scene.hpp"

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/io/manifest.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using navee::demo::LampState;
using navee::demo::Rng;

constexpr const char* kLightTask = "traffic_light_state";
constexpr const char* kPresenceTask = "waymo_person";
constexpr const char* kObjectTask = "pedestrian";

navee::BoundingBox to_box(const navee::demo::Rect& r) {
  return {static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width), static_cast<double>(r.height)};
}

template <typename T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<size_t>(rng.between(0, static_cast<int>(i - 1)))]);
}

int run(const fs::path& out, int frames, uint64_t seed) {
  if (frames < 1 || frames > 100000) navee::fail("--frames {}: expected 1 to 100000", frames);
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(out / "frames");

  // Layout first (how many lights per frame), then labels dealt out over the whole set.
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 1);
  std::vector<int> lights_per_frame(static_cast<size_t>(frames));
  for (int& n : lights_per_frame) n = rng.between(1, 3);
  std::vector<LampState> states;
  for (const int n : lights_per_frame)
    for (int i = 0; i < n; ++i) states.push_back(static_cast<LampState>(states.size() % 4));
  shuffle(states, rng);
  std::vector<char> person(static_cast<size_t>(frames), 0);  // not vector<bool>: shuffle swaps elements
  for (int f = 0; f < frames / 2; ++f) person[static_cast<size_t>(f)] = 1;
  shuffle(person, rng);

  std::vector<navee::ManifestRecord> records;
  std::map<std::string, int> counts;
  size_t next_state = 0;
  for (int f = 0; f < frames; ++f) {
    const std::vector<LampState> frame_states(states.begin() + static_cast<std::ptrdiff_t>(next_state),
                                              states.begin() + static_cast<std::ptrdiff_t>(next_state) +
                                                  lights_per_frame[static_cast<size_t>(f)]);
    next_state += frame_states.size();
    const navee::demo::Scene scene = navee::demo::make_scene(rng, frame_states, person[static_cast<size_t>(f)] != 0);
    const std::string frame_id = fmt::format("demo-{:04d}", f);
    const fs::path image = out / "frames" / (frame_id + ".png");
    navee::write_png(image, navee::demo::render_scene(scene));

    const auto add = [&](std::string id, std::string task, std::string label, std::optional<navee::BoundingBox> box) {
      navee::ManifestRecord r;
      r.id = std::move(id);
      r.image = image;
      r.box = box;
      r.task = std::move(task);
      r.label = std::move(label);
      ++counts[r.task + " " + r.label];
      records.push_back(std::move(r));
    };
    for (size_t i = 0; i < scene.lights.size(); ++i)
      add(fmt::format("{}/light-{}", frame_id, i + 1), kLightTask,
          std::string(navee::demo::lamp_label(scene.lights[i].state)), to_box(scene.lights[i].housing));
    const std::string person_label = scene.pedestrians.empty() ? "no" : "yes";
    add(frame_id + "/person", kPresenceTask, person_label, std::nullopt);
    add(frame_id + "/object", kObjectTask, person_label,
        to_box(scene.pedestrians.empty() ? scene.cones.front().box() : scene.pedestrians.front().box()));
  }
  navee::write_manifest(out / "manifest.jsonl", records);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "wrote %d frames (640x360 PNG) and %zu records to %s in %.1f s:", frames, records.size(),
               (out / "manifest.jsonl").string().c_str(), seconds);
  for (const auto& [key, n] : counts) std::fprintf(stderr, " %s %d,", key.c_str(), n);
  std::fprintf(stderr, "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write synthetic labelled driving frames (PNG) and a navee manifest for the demo"};
  std::string out;
  int frames = 24;
  uint64_t seed = 1;
  app.add_option("--out,-o", out, "output folder (frames/*.png and manifest.jsonl)")->required();
  app.add_option("--frames", frames, "number of frames")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return run(out, frames, seed);
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-demo-scenes: error: %s\n", e.what());
    return 1;
  } catch (const fs::filesystem_error& e) {
    std::fprintf(stderr, "navee-demo-scenes: error: %s\n", e.what());
    return 1;
  }
}
