// libFuzzer target: any bytes as an OSM document. The loader may reject them with navee::Error (and may
// warn about elements), but must never crash, hang or read out of bounds. Routing runs over whatever
// loaded, since a map that loads is a map the rest of the pipeline will use.

#include <navee/core/error.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/routing.hpp>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const navee::nav::LaneletMap map = navee::nav::load_buffer(bytes, {}, "<fuzz>");
    const navee::nav::RoutingGraph graph(map);
    if (map.lanelets.size() >= 2) {
      try {
        (void)graph.shortest_route(map.lanelets.front().id, map.lanelets.back().id);
      } catch (const navee::Error&) {
      }
    }
  } catch (const navee::Error&) {
  }
  return 0;
}
