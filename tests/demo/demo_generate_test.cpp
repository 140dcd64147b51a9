// The scene generator's library API (tools/demo_generate.hpp, demo_drive_scene.hpp), as the trainer and
// the demo tools call it: the same (seed, index) gives the same bytes; labels are balanced over aligned
// blocks of 4 frames and every task is present; each object's box is exactly where its pixels are (what
// removing the object from the scene changes lies inside its box and reaches each of its sides); lit lamps
// show their label's colour; drive frames place lights and objects by distance and label them.

#include "demo_drive_scene.hpp"
#include "demo_generate.hpp"

#include <navee/core/error.hpp>
#include <navee/io/manifest.hpp>

#include "support/demo_frames.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace navee::demo {
namespace {

BoundingBox to_bbox(const Rect& r) { return {double(r.x), double(r.y), double(r.width), double(r.height)}; }

bool inside_frame(const Rect& r, int w, int h) { return r.x >= 0 && r.y >= 0 && r.x + r.width <= w && r.y + r.height <= h; }

int overlap(const Rect& a, const Rect& b) {
  const int w = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const int h = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  return w > 0 && h > 0 ? w * h : 0;
}

// The pixels that change when object i is left out of the scene: their bounding rectangle, and whether
// any lies outside the object's box.
struct Footprint {
  Rect bounds;
  int outside = 0, changed = 0;
};
Footprint footprint_of(const Scene& scene, const ImageRGB8& with, size_t i) {
  Scene without = scene;
  without.objects.erase(without.objects.begin() + static_cast<std::ptrdiff_t>(i));
  const ImageRGB8 other = render_scene(without);
  const Rect& b = scene.objects[i].box;
  Footprint f;
  int x0 = with.width, y0 = with.height, x1 = -1, y1 = -1;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      const uint8_t *p = with.at(x, y), *q = other.at(x, y);
      if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) continue;
      ++f.changed;
      if (x < b.x || y < b.y || x >= b.x + b.width || y >= b.y + b.height) ++f.outside;
      x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
  f.bounds = {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
  return f;
}

// Every object of the scene whose box no other object overlaps: its pixels fill its box to each side
// (within a pixel: antialiased edges may round to the background), and none lies outside it.
void expect_boxes_match_pixels(const Scene& scene, const ImageRGB8& image, const std::string& where) {
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    SCOPED_TRACE(where + " object " + std::to_string(i) + " " + std::string(kind_name(o.kind)));
    ASSERT_TRUE(inside_frame(o.box, scene.width, scene.height));
    const Footprint f = footprint_of(scene, image, i);
    ASSERT_GT(f.changed, 0) << "nothing drawn";
    EXPECT_EQ(f.outside, 0) << "pixels outside the box";
    bool alone = true;
    for (size_t j = 0; j < scene.objects.size(); ++j)
      if (j != i && overlap(o.box, scene.objects[j].box) > 0) alone = false;
    if (!alone) continue;
    EXPECT_LE(f.bounds.x - o.box.x, 1);
    EXPECT_LE(f.bounds.y - o.box.y, 1);
    EXPECT_LE((o.box.x + o.box.width) - (f.bounds.x + f.bounds.width), 1);
    EXPECT_LE((o.box.y + o.box.height) - (f.bounds.y + f.bounds.height), 1);
  }
}

GenerateOptions clear_days() {
  GenerateOptions o;
  o.conditions = false;
  return o;
}

TEST(DemoGenerate, SameSeedAndIndexSameBytesOthersDiffer) {
  const GeneratedFrame a = generate_frame(7, 5), b = generate_frame(7, 5);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) {
    EXPECT_EQ(a.records[i].task, b.records[i].task);
    EXPECT_EQ(a.records[i].label, b.records[i].label);
    EXPECT_EQ(a.records[i].object, b.records[i].object);
    EXPECT_EQ(a.records[i].box.has_value(), b.records[i].box.has_value());
    if (a.records[i].box) {
      EXPECT_EQ(*a.records[i].box, *b.records[i].box);
    }
  }
  EXPECT_NE(a.image.pixels, generate_frame(8, 5).image.pixels);
  EXPECT_NE(a.image.pixels, generate_frame(7, 6).image.pixels);
}

TEST(DemoGenerate, LabelsAreBalancedAndEveryTaskIsPresent) {
  std::map<std::string, int> counts;
  std::set<std::string> kinds, lighting, weather;
  int occluded = 0, blurred = 0;
  constexpr int kFrames = 48;  // 12 aligned blocks of 4
  for (int i = 0; i < kFrames; ++i) {
    const GeneratedFrame f = generate_frame(11, static_cast<uint64_t>(i));
    ASSERT_EQ(f.image.width, 640);
    ASSERT_EQ(f.image.height, 360);
    std::set<std::string> ids;
    for (const LabelledRecord& r : f.records) {
      ++counts[r.task + "/" + r.label];
      EXPECT_TRUE(ids.insert(r.task + " " + r.object).second) << "frame " << i << ": " << r.task << " " << r.object << " twice";
      if (r.box) {
        EXPECT_TRUE(inside_frame(*r.box, 640, 360)) << "frame " << i << " " << r.object;
      }
      EXPECT_EQ(r.box.has_value(), r.task.rfind("waymo_", 0) != 0) << r.task << ": box tasks have boxes, frame tasks none";
    }
    for (const SceneObject& o : f.scene.objects) {
      kinds.insert(std::string(kind_name(o.kind)));
      occluded += o.occluded > 0 ? 1 : 0;
    }
    lighting.insert(std::string(lighting_name(f.scene.conditions.lighting)));
    weather.insert(std::string(weather_name(f.scene.conditions.weather)));
    blurred += f.scene.conditions.blur ? 1 : 0;
  }
  for (const std::string& task : generated_tasks()) {
    if (task == "traffic_light_state") continue;
    SCOPED_TRACE(task);
    EXPECT_GT(counts[task + "/yes"], 10);
    if (task.rfind("waymo_", 0) == 0) {
      EXPECT_EQ(counts[task + "/yes"], kFrames / 2);  // exact: a permutation of the four pairs per block
      EXPECT_EQ(counts[task + "/no"], kFrames / 2);
    } else {
      EXPECT_EQ(counts[task + "/yes"], counts[task + "/no"]);  // a "no" for every "yes", frame by frame
    }
  }
  const int red = counts["traffic_light_state/red"];
  EXPECT_GT(red, 10);
  for (const char* s : {"yellow", "green", "off"}) EXPECT_EQ(counts[std::string("traffic_light_state/") + s], red) << s;
  EXPECT_EQ(kinds.size(), 11u) << "every kind of object appears";
  EXPECT_EQ(lighting.size(), 3u);
  EXPECT_EQ(weather.size(), 3u);
  EXPECT_GT(occluded, 0);
  EXPECT_GT(blurred, 0);
}

TEST(DemoGenerate, AllNegativesGivesEveryOtherObjectANo) {
  GenerateOptions o;
  o.all_negatives = true;
  const GeneratedFrame f = generate_frame(3, 2, o);
  for (const char* task : {"pedestrian", "cyclist", "vehicle", "animal"}) {
    size_t n = 0;
    for (const LabelledRecord& r : f.records) n += r.task == task ? 1 : 0;
    EXPECT_EQ(n, f.scene.objects.size()) << task;
  }
}

TEST(DemoGenerate, BoxesAreWhereTheObjectsArePixels) {
  for (uint64_t i = 0; i < 6; ++i) {
    const GeneratedFrame f = generate_frame(5, i, clear_days());
    expect_boxes_match_pixels(f.scene, f.image, "frame " + std::to_string(i));
  }
}

TEST(DemoGenerate, LitLampsShowTheirLabel) {
  int checked = 0;
  for (uint64_t i = 0; i < 8; ++i) {
    const GeneratedFrame f = generate_frame(9, i, clear_days());
    for (const LabelledRecord& r : f.records) {
      if (r.task != "traffic_light_state") continue;
      const BoundingBox b = to_bbox(*r.box);
      // The housing is dark at its corners.
      const uint8_t* corner = f.image.at(r.box->x + 1, r.box->y + 1);
      EXPECT_LT(std::max({corner[0], corner[1], corner[2]}), 70) << r.object;
      if (std::min(r.box->width, r.box->height) < 12) continue;  // far lights: a lamp's ring is a few pixels
      EXPECT_EQ(test::lamps_show(f.image, b, r.label), "") << "frame " << i << " " << r.object;
      ++checked;
    }
  }
  EXPECT_GT(checked, 8);
}

TEST(DemoGenerate, OptionsOutOfRangeAreRefused) {
  GenerateOptions o;
  o.width = 100;
  EXPECT_THROW(generate_frame(1, 0, o), Error);
  o.width = 320;
  o.height = 180;
  const GeneratedFrame small = generate_frame(1, 0, o);
  EXPECT_EQ(small.image.width, 320);
  for (const LabelledRecord& r : small.records)
    if (r.box) {
      EXPECT_TRUE(inside_frame(*r.box, 320, 180)) << r.object;
    }
}

DriveSceneSpec drive_spec() {
  DriveSceneSpec s;
  s.scenery_seed = 42;
  return s;
}

TEST(DemoDriveScene, ALightGrowsAsTheStopLineNears) {
  int previous = 0;
  for (const double d : {60.0, 40.0, 20.0, 5.0}) {
    DriveSceneSpec spec = drive_spec();
    spec.light = DriveLight{d, 1.0, LampState::Red, true, false};
    const Scene scene = make_drive_scene(spec);
    ASSERT_EQ(scene.lights.size(), 1u);
    const Rect& h = scene.lights.front().housing;
    EXPECT_TRUE(inside_frame(h, 640, 360));
    EXPECT_GT(h.width, previous) << d << " m";
    previous = h.width;
    if (h.width >= 12) {
      EXPECT_EQ(test::lamps_show(render_scene(scene), to_bbox(h), "red"), "") << d << " m";
    }
  }
  DriveSceneSpec spec = drive_spec();
  spec.light = DriveLight{10.0, 0.0, LampState::Green, true, true};
  const Scene wide = make_drive_scene(spec);
  EXPECT_GT(wide.lights.front().housing.width, wide.lights.front().housing.height) << "horizontal housing";
  EXPECT_EQ(test::lamps_show(render_scene(wide), to_bbox(wide.lights.front().housing), "green"), "");
}

TEST(DemoDriveScene, ObjectsByDistanceWithBoxesOnTheirPixelsAndLabels) {
  DriveSceneSpec spec = drive_spec();
  spec.crosswalk_m = 20.0;
  DriveObject walker;
  walker.distance_m = 22.0;
  walker.lateral_m = -6.0;
  DriveObject rider = walker;
  rider.kind = ObjectKind::Cyclist;
  rider.lateral_m = 6.0;
  DriveObject car;
  car.kind = ObjectKind::Car;
  car.view = View::Rear;
  car.distance_m = 12.0;
  car.lateral_m = 0.0;
  DriveObject dog = walker;
  dog.kind = ObjectKind::Dog;
  dog.distance_m = 40.0;
  dog.lateral_m = 5.0;
  spec.objects = {walker, rider, car, dog};
  const Scene scene = make_drive_scene(spec);
  ASSERT_EQ(scene.objects.size(), 4u);
  // Far to near; the nearer car is lower in the frame and larger than the far dog.
  EXPECT_EQ(scene.objects.front().kind, ObjectKind::Dog);
  EXPECT_EQ(scene.objects.back().kind, ObjectKind::Car);
  EXPECT_GT(scene.objects.back().box.y + scene.objects.back().box.height, scene.objects.front().box.y + scene.objects.front().box.height);
  EXPECT_GE(scene.crosswalk_y, scene.horizon);
  const ImageRGB8 image = render_scene(scene);
  expect_boxes_match_pixels(scene, image, "drive");

  Rng rng(1);
  std::map<std::string, std::string> labels;  // task/object -> label
  for (const LabelledRecord& r : scene_records(scene, rng, true)) labels[r.task + "/" + r.object] = r.label;
  EXPECT_EQ(labels["animal/object-1"], "yes");
  EXPECT_EQ(labels["vehicle/object-1"], "no");
  EXPECT_EQ(labels["vehicle/object-4"], "yes");
  EXPECT_EQ(labels["waymo_person/frame"], "yes");
  EXPECT_EQ(labels["waymo_vehicle/frame"], "yes");
  EXPECT_EQ(labels.count("traffic_light_state/light-1"), 0u);
}

}  // namespace
}  // namespace navee::demo
