#pragma once
// Fixture files under ../shared that tests of several areas open (pass them to shared_path or
// NAVEE_REQUIRE_SHARED).

namespace navee::test {

inline constexpr const char* kTextModel = "fixtures/models/tiny-llava-text-f16.gguf";  // with its vocabulary
inline constexpr const char* kMmproj15 = "fixtures/models/tiny-llava15-mmproj-f16.gguf";
inline constexpr const char* kAutowareMap = "fixtures/maps/autoware_sample_map.osm";
inline constexpr const char* kLanelet2Map = "fixtures/maps/lanelet2_mapping_example.osm";

}  // namespace navee::test
