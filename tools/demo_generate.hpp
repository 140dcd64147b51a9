#pragma once
// The demo scene generator as a library (target navee_demo_scene): labelled synthetic driving frames for
// the shipped tasks (config/tasks/*.yaml), made on demand from (seed, index) so that a trainer can render
// hundreds of thousands of them without files, and navee-demo-scenes can write the same frames as a set.
//
//   navee::demo::GenerateOptions o;             // 640x360, varied lighting/weather/noise
//   auto f = navee::demo::generate_frame(seed, i, o);
//   for (const auto& r : f.records) ...         // r.task, r.label, r.box (nullopt: a frame-level task)
//
// Records, per frame (ids of config/tasks):
//   - traffic_light_state: one per traffic light, its housing's box, red | yellow | green | off;
//   - pedestrian, cyclist, vehicle, animal (CODA's object tasks, coda.yaml): yes with the box of each object
//     of the task's own category; no with the box of other objects (the other categories, and distractors
//     such as cones, bins and barriers), as many "no" as "yes" per frame by default (see all_negatives);
//   - waymo_person, waymo_vehicle (waymo.yaml): one per frame, no box: is there a person (a pedestrian or a
//     cyclist) / a vehicle anywhere in the frame.
// Balance: frame indices are dealt out in aligned blocks of 4 (4k .. 4k+3): in each block the lamp states
// of every light slot are a permutation of the four states, and the frame-level pairs (person, vehicle)
// are a permutation of the four combinations. So over any n aligned blocks each lamp state, and yes/no of
// each frame-level task, are exactly equally frequent; the object tasks get as many "no" as "yes" records
// frame by frame. Chance level is therefore 25% (lights) and 50% (every yes/no task).
//
// Boxes are in pixels of the frame, inside it, and are the object's whole extent as drawn (an occluder
// drawn in front of part of an object, GenerateOptions::conditions, does not shrink its box).
// Determinism: the same (seed, index, options) gives the same layout and labels on every platform (splitmix
// integers); pixels are computed in float and could differ by a level between two libm builds.

#include "demo_scene.hpp"

#include <navee/core/image.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace navee::demo {

struct GenerateOptions {
  int width = 640, height = 360;  // 320..4096 x 180..4096
  // Vary lighting (day, dusk, night), weather (clear, rain, fog), noise, blur and partial occlusion per
  // frame (drawn from the seed). false: every frame a clear day with light sensor noise, no occluders (what
  // pixel-exact tests want).
  bool conditions = true;
  // CODA-style negatives: every object also gives a "no" record for each object task whose category it is
  // not (unbalanced: about 3 "no" per "yes"). false (default): as many "no" as "yes" per task and frame.
  bool all_negatives = false;
};

struct LabelledRecord {
  std::string task;         // a task id of config/tasks
  std::string label;        // one of the task's label names
  std::optional<Rect> box;  // box tasks: the labelled object's box; frame tasks: nullopt
  std::string object;       // what it looks at, unique in the frame: "light-1", "object-3", "frame"
};

struct GeneratedFrame {
  ImageRGB8 image;
  Scene scene;  // the layout behind the image (objects, lights, conditions)
  std::vector<LabelledRecord> records;
};

// Frame `index` of the set made with `seed` (throws navee::Error on options out of range).
GeneratedFrame generate_frame(uint64_t seed, uint64_t index, const GenerateOptions& options = {});

// The records of a scene, as generate_frame labels it (navee-demo-drive labels its frames with it too):
// lights, the object tasks (rng picks which other objects give the "no" records) and the frame tasks.
std::vector<LabelledRecord> scene_records(const Scene& scene, Rng& rng, bool all_negatives);

// The task ids generate_frame labels, in a fixed order.
const std::vector<std::string>& generated_tasks();

}  // namespace navee::demo
