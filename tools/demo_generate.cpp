// generate_frame: balanced, labelled frames from (seed, index) (see demo_generate.hpp).

#include "demo_generate.hpp"

#include <navee/core/error.hpp>

#include <array>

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

}  // namespace

const std::vector<std::string>& generated_tasks() {
  static const std::vector<std::string> tasks = {"traffic_light_state", "pedestrian", "waymo_person"};
  return tasks;
}

GeneratedFrame generate_frame(uint64_t seed, uint64_t index, const GenerateOptions& options) {
  if (options.width < 320 || options.width > 4096 || options.height < 180 || options.height > 4096)
    fail("generate_frame: {} x {} pixels: expected 320..4096 by 180..4096", options.width, options.height);
  const uint64_t block = index / 4;
  const int slot = static_cast<int>(index % 4);
  const int first_lamp = block_permutation(seed, block, kSaltLamps)[static_cast<size_t>(slot)];
  const int presence = block_permutation(seed, block, kSaltPresence)[static_cast<size_t>(slot)];
  // Every frame of a block has the same number of lights, so that each light slot sees all four states.
  const int lights = Rng(seed ^ block * 0x9E3779B97F4A7C15ull ^ kSaltLightCount).between(1, 3);
  std::vector<LampState> states;
  for (int i = 0; i < lights; ++i) states.push_back(static_cast<LampState>((first_lamp + i) % 4));

  Rng rng(seed * 0xD1B54A32D192ED03ull ^ index * 0x9E3779B97F4A7C15ull ^ kSaltLayout);
  GeneratedFrame f;
  f.scene = make_scene(rng, states, (presence & 1) != 0);
  f.image = render_scene(f.scene);
  for (size_t i = 0; i < f.scene.lights.size(); ++i)
    f.records.push_back({"traffic_light_state", std::string(lamp_label(f.scene.lights[i].state)),
                         f.scene.lights[i].housing, "light-" + std::to_string(i + 1)});
  const bool person = !f.scene.pedestrians.empty();
  f.records.push_back({"pedestrian", person ? "yes" : "no",
                       person ? f.scene.pedestrians.front().box() : f.scene.cones.front().box(), "object-1"});
  f.records.push_back({"waymo_person", person ? "yes" : "no", std::nullopt, "frame"});
  return f;
}

}  // namespace navee::demo
