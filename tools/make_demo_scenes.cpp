// navee-demo-scenes: a labelled driving set made at demo time, so that `navee profile`, `select` and
// `report` run end to end without a dataset download: N synthetic frames (PNG, frames/demo-NNNN.png) and
// DIR/manifest.jsonl in navee's manifest format, with the records of demo_generate.hpp's generate_frame
// for every shipped task that applies:
//   - traffic_light_state (config/tasks/bosch.yaml): one per traffic light, its housing's box, red |
//     yellow | green | off;
//   - pedestrian, cyclist, vehicle, animal (coda.yaml): per object box, yes for the task's own category,
//     no for objects of the other categories and distractors (cones, bins, barriers), as many "no" as
//     "yes" per frame (--all-negatives: every other object, CODA-style);
//   - waymo_person, waymo_vehicle (waymo.yaml): one per frame, no box.
// Record ids: FRAME/light-K, FRAME/object-K/TASK, FRAME/TASK. Labels are balanced over each aligned block
// of 4 frames (lamp states and the frame tasks exactly; see demo_generate.hpp); splits are left to the
// loader (by id hash). The same seed gives the same manifest and frames (--frames N is a prefix of a
// larger set with that seed).

#include "demo_generate.hpp"

#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/io/manifest.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string out;
  int frames = 24;
  uint64_t seed = 1;
  int width = 640, height = 360;
  bool clear = false, all_negatives = false;
  int threads = 0;
};

navee::BoundingBox to_box(const navee::demo::Rect& r) {
  return {static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width), static_cast<double>(r.height)};
}

int run(const Options& o) {
  if (o.frames < 1 || o.frames > 1000000) navee::fail("--frames {}: expected 1 to 1000000", o.frames);
  if (o.threads < 0 || o.threads > 256) navee::fail("--threads {}: expected 0 (all cores) to 256", o.threads);
  const auto start = std::chrono::steady_clock::now();
  const fs::path out = o.out;
  fs::create_directories(out / "frames");
  navee::demo::GenerateOptions g;
  g.width = o.width;
  g.height = o.height;
  g.conditions = !o.clear;
  g.all_negatives = o.all_negatives;
  (void)navee::demo::generate_frame(o.seed, 0, g);  // options out of range fail here, before the threads start

  // Frames are independent: rendered and written in parallel, records kept per frame in frame order.
  std::vector<std::vector<navee::ManifestRecord>> per_frame(static_cast<size_t>(o.frames));
  navee::ThreadPool pool(o.threads);
  pool.parallel_for(o.frames, 1, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f) {
      const navee::demo::GeneratedFrame frame = navee::demo::generate_frame(o.seed, static_cast<uint64_t>(f), g);
      const std::string frame_id = fmt::format("demo-{:04d}", f);
      const fs::path image = out / "frames" / (frame_id + ".png");
      navee::write_png(image, frame.image);
      for (const navee::demo::LabelledRecord& l : frame.records) {
        navee::ManifestRecord r;
        r.id = !l.box ? frame_id + "/" + l.task
               : l.task == "traffic_light_state" ? frame_id + "/" + l.object
                                                 : frame_id + "/" + l.object + "/" + l.task;
        r.image = image;
        if (l.box) r.box = to_box(*l.box);
        r.task = l.task;
        r.label = l.label;
        per_frame[static_cast<size_t>(f)].push_back(std::move(r));
      }
    }
  });
  std::vector<navee::ManifestRecord> records;
  std::map<std::string, int> counts;
  for (auto& frame : per_frame)
    for (navee::ManifestRecord& r : frame) {
      ++counts[r.task + " " + r.label];
      records.push_back(std::move(r));
    }
  navee::write_manifest(out / "manifest.jsonl", records);

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "wrote %d frames (%dx%d PNG%s) and %zu records to %s in %.1f s:", o.frames, o.width, o.height,
               o.clear ? ", clear days" : "", records.size(), (out / "manifest.jsonl").string().c_str(), seconds);
  for (const auto& [key, n] : counts) std::fprintf(stderr, " %s %d,", key.c_str(), n);
  std::fprintf(stderr, "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write synthetic labelled driving frames (PNG) and a navee manifest for the shipped tasks"};
  Options o;
  app.add_option("--out,-o", o.out, "output folder (frames/*.png and manifest.jsonl)")->required();
  app.add_option("--frames", o.frames, "number of frames")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  app.add_option("--width", o.width, "frame width in pixels (320..4096)")->capture_default_str();
  app.add_option("--height", o.height, "frame height in pixels (180..4096)")->capture_default_str();
  app.add_flag("--clear", o.clear, "every frame a clear day without occluders (default: varied lighting, weather, "
                                   "noise, blur, occlusion)");
  app.add_flag("--all-negatives", o.all_negatives,
               "CODA-style object records: every object is a 'no' for each other category's task");
  app.add_option("--threads", o.threads, "rendering threads (0: all cores)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-demo-scenes: error: %s\n", e.what());
    return 1;
  } catch (const fs::filesystem_error& e) {
    std::fprintf(stderr, "navee-demo-scenes: error: %s\n", e.what());
    return 1;
  }
}
