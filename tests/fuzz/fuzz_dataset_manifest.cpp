// libFuzzer target: the JSONL manifest parser on arbitrary bytes. Any input must end in records and
// problems or a navee::Error, never a crash, a sanitizer report or a hang.

#include <navee/core/error.hpp>
#include <navee/io/manifest.hpp>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  navee::ManifestLoadOptions o;
  o.check_images = false;  // no file system access per input
  o.known_labels = {{"pedestrian", {"yes", "no"}}, {"traffic_light_state", {"red", "yellow", "green", "off"}}};
  try {
    const auto m = navee::parse_manifest(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.jsonl", o);
    (void)navee::format_problems(m.problems);
  } catch (const navee::Error&) {
  }
  return 0;
}
