#pragma once
// Internal: the second loader pass, turning OSM relations into lanelets, areas and regulatory elements.

#include <navee/nav/map.hpp>

namespace navee::nav::detail {

// Fills map.lanelets, map.areas and map.regulatory_elements from map.nodes/ways/relations (already
// indexed) and appends a warning for every element it has to skip or repair.
void build_lanelet_layers(LaneletMap& map);

}  // namespace navee::nav::detail
