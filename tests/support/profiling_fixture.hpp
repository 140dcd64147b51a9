#pragma once
// Small profiling set-ups on the tiny LLaVA fixtures: task YAML and manifests written into a temp dir.

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace navee::test {

// Three tasks, one per scoring mode; `light` crops to the record's box.
inline constexpr const char* kProfilerTasksYaml = R"(tasks:
  - id: pedestrian
    question: "Is there a pedestrian in the image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
  - id: light
    question: "What colour is the traffic light?"
    labels:
      - {name: red, answers: [Red, red light]}
      - {name: green, answers: [Green]}
      - {name: yellow, answers: [Yellow, Amber]}
    scoring: sequence
    crop: {mode: box, margin: 0.2, min_size: 32}
  - id: colour
    question: "Name the main colour."
    labels:
      - {name: red, answers: [Red]}
      - {name: blue, answers: [Blue]}
    scoring: generate
    max_answer_tokens: 3
)";

// `n` records over the fixture images, cycling tasks; consecutive records share an image so that the
// profiler's prefix reuse is exercised.
inline std::string profiler_manifest_jsonl(int n) {
  const std::vector<std::string> images = {shared_path("fixtures/images/tile336.png").string(),
                                           shared_path("fixtures/images/road1280x720.png").string(),
                                           shared_path("fixtures/images/portrait450x1000.jpg").string()};
  const std::vector<std::string> tasks = {"pedestrian", "pedestrian", "light", "colour"};
  const std::vector<std::vector<std::string>> labels = {{"yes", "no"}, {"yes", "no"}, {"red", "green", "yellow"}, {"red", "blue"}};
  const std::vector<std::string> splits = {"train", "calibration", "test"};
  std::string s;
  for (int i = 0; i < n; ++i) {
    const size_t t = static_cast<size_t>(i) % tasks.size();
    const auto& lab = labels[t];
    s += "{\"id\": \"r" + std::to_string(i) + "\", \"image\": \"" + images[static_cast<size_t>(i / 4) % images.size()] +
         "\", \"task\": \"" + tasks[t] + "\", \"label\": \"" + lab[static_cast<size_t>(i) % lab.size()] + "\"";
    if (tasks[t] == "light") s += ", \"box\": [" + std::to_string(40 + 7 * i) + ", 30, 24, 60]";
    s += ", \"split\": \"" + splits[static_cast<size_t>(i) % 3] + "\"}\n";
  }
  return s;
}

}  // namespace navee::test
