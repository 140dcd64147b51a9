#pragma once
// Loading Lanelet2 / Autoware OSM maps with pugixml.
//
// Node positions: Autoware's `local_x`/`local_y` (and `ele`) tags when present; otherwise lat/lon
// projected with `projector` when given, or with Lanelet2's UtmProjector about `origin` (default: the
// file's first node with lat/lon). Malformed XML throws navee::Error naming the source and the parser's
// byte offset and description; broken elements become LaneletMap::warnings with their ids.

#include <navee/nav/map.hpp>
#include <navee/nav/projection.hpp>

#include <filesystem>
#include <optional>
#include <string_view>

namespace navee::nav {

struct LoadOptions {
  std::optional<ProjectorInfo> projector;  // e.g. from load_projector_info(); overrides `origin`
  std::optional<GeoPoint> origin;          // UtmProjector origin for plain Lanelet2 maps
  bool prefer_local_xy = true;             // use local_x/local_y tags when a node has both
};

LaneletMap load_file(const std::filesystem::path& path, const LoadOptions& options = {});
LaneletMap load_buffer(std::string_view xml, const LoadOptions& options = {},
                       std::string_view source_name = "<buffer>");

}  // namespace navee::nav
