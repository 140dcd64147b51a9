#pragma once
// The Autoware sample map and a route across its two signalised intersections, shared by the nav tests.
// Found by inspecting the map: 113 -> 57 (left turn under traffic light 1018, past crosswalks) -> ... ->
// 18 (left turn under traffic light 1026) -> 10848 (10 km/h zone). Each pair is a successor pair.

#include "support/shared_data.hpp"

#include <navee/nav/osm_loader.hpp>

#include <vector>

namespace navee::nav::test_data {

inline constexpr const char* kMap = "fixtures/maps/autoware_sample_map.osm";
inline const std::vector<Id> kRoute{113, 57, 116, 9183, 9494, 9463, 9107, 18, 10848};

inline const LaneletMap& sample_map() {
  static const LaneletMap map = load_file(navee::test::shared_path(kMap));
  return map;
}

}  // namespace navee::nav::test_data
