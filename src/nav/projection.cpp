// Projections between WGS84 and map metres with GeographicLib, as Autoware and Lanelet2 do them.

#include <navee/core/error.hpp>
#include <navee/nav/projection.hpp>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/MGRS.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

namespace navee::nav {

struct Projector::Impl {
  ProjectorInfo info;
  // UTM-based projectors (mgrs, local_cartesian_utm, utm): the fixed zone and the offset subtracted.
  int zone = 0;
  bool northp = true;
  double offset_x = 0.0;
  double offset_y = 0.0;
  std::optional<GeographicLib::LocalCartesian> local_cartesian;
  std::optional<GeographicLib::TransverseMercator> transverse_mercator;
};

namespace {

// UTM coordinates of a point in a fixed zone. Points just outside the zone are transferred into it, like
// Lanelet2's UtmProjector, so that a map straddling a zone border stays one continuous frame.
void utm_in_zone(const GeoPoint& geo, int zone, bool northp, double& x, double& y) {
  int point_zone = 0;
  bool point_northp = true;
  GeographicLib::UTMUPS::Forward(geo.lat, geo.lon, point_zone, point_northp, x, y, zone);
  if (point_northp != northp) {
    int transferred_zone = 0;
    double tx = 0.0;
    double ty = 0.0;
    GeographicLib::UTMUPS::Transfer(point_zone, point_northp, x, y, zone, northp, tx, ty, transferred_zone);
    x = tx;
    y = ty;
  }
}

std::string type_name(ProjectorType type) {
  switch (type) {
    case ProjectorType::mgrs: return "MGRS";
    case ProjectorType::local_cartesian_utm: return "LocalCartesianUTM";
    case ProjectorType::local_cartesian: return "LocalCartesian";
    case ProjectorType::transverse_mercator: return "TransverseMercator";
    case ProjectorType::utm: return "UTM";
    case ProjectorType::local: return "Local";
  }
  return "?";
}

}  // namespace

Projector::Projector(const ProjectorInfo& info) {
  auto impl = std::make_shared<Impl>();
  impl->info = info;
  try {
    switch (info.type) {
      case ProjectorType::mgrs: {
        int precision = 0;
        // The south-west corner of the 100 km square: MGRS local coordinates are metres from it.
        GeographicLib::MGRS::Reverse(info.mgrs_grid, impl->zone, impl->northp, impl->offset_x, impl->offset_y,
                                     precision, false);
        if (precision != 0) fail("MGRS projector: mgrs_grid '{}' must name a 100 km square (e.g. 54SUE)", info.mgrs_grid);
        if (impl->zone == 0) fail("MGRS projector: mgrs_grid '{}' is a polar (UPS) square, not supported", info.mgrs_grid);
        break;
      }
      case ProjectorType::local_cartesian_utm:
      case ProjectorType::utm: {
        GeographicLib::UTMUPS::Forward(info.origin.lat, info.origin.lon, impl->zone, impl->northp, impl->offset_x,
                                       impl->offset_y);
        break;
      }
      case ProjectorType::local_cartesian:
        impl->local_cartesian.emplace(info.origin.lat, info.origin.lon, info.origin.alt);
        break;
      case ProjectorType::transverse_mercator: {
        if (!(info.scale_factor > 0.0) || !std::isfinite(info.scale_factor))
          fail("TransverseMercator projector: scale_factor must be positive, got {}", info.scale_factor);
        impl->transverse_mercator.emplace(GeographicLib::Constants::WGS84_a(), GeographicLib::Constants::WGS84_f(),
                                          info.scale_factor);
        impl->transverse_mercator->Forward(info.origin.lon, info.origin.lat, info.origin.lon, impl->offset_x,
                                           impl->offset_y);
        break;
      }
      case ProjectorType::local: break;
    }
  } catch (const GeographicLib::GeographicErr& e) {
    fail("{} projector: {}", type_name(info.type), e.what());
  }
  impl_ = std::move(impl);
}

const ProjectorInfo& Projector::info() const { return impl_->info; }

bool Projector::is_geographic() const { return impl_->info.type != ProjectorType::local; }

Projector::MapPoint Projector::forward(const GeoPoint& geo) const {
  const Impl& p = *impl_;
  if (!std::isfinite(geo.lat) || !std::isfinite(geo.lon) || std::abs(geo.lat) > 90.0 || std::abs(geo.lon) > 540.0)
    fail("{} projector: invalid latitude/longitude ({}, {})", type_name(p.info.type), geo.lat, geo.lon);
  MapPoint out{0.0, 0.0, geo.alt};
  try {
    switch (p.info.type) {
      case ProjectorType::mgrs:
      case ProjectorType::local_cartesian_utm:
      case ProjectorType::utm:
        utm_in_zone(geo, p.zone, p.northp, out.x, out.y);
        out.x -= p.offset_x;
        out.y -= p.offset_y;
        break;
      case ProjectorType::local_cartesian:
        p.local_cartesian->Forward(geo.lat, geo.lon, geo.alt, out.x, out.y, out.z);
        break;
      case ProjectorType::transverse_mercator:
        p.transverse_mercator->Forward(p.info.origin.lon, geo.lat, geo.lon, out.x, out.y);
        out.x -= p.offset_x;
        out.y -= p.offset_y;
        break;
      case ProjectorType::local:
        fail("Local projector: the map has no geographic frame; lat/lon ({}, {}) cannot be projected", geo.lat,
             geo.lon);
    }
  } catch (const GeographicLib::GeographicErr& e) {
    fail("{} projector: cannot project ({}, {}): {}", type_name(p.info.type), geo.lat, geo.lon, e.what());
  }
  return out;
}

GeoPoint Projector::reverse(const MapPoint& point) const {
  const Impl& p = *impl_;
  GeoPoint out{0.0, 0.0, point.z};
  try {
    switch (p.info.type) {
      case ProjectorType::mgrs:
      case ProjectorType::local_cartesian_utm:
      case ProjectorType::utm:
        GeographicLib::UTMUPS::Reverse(p.zone, p.northp, point.x + p.offset_x, point.y + p.offset_y, out.lat, out.lon,
                                       false);
        break;
      case ProjectorType::local_cartesian:
        p.local_cartesian->Reverse(point.x, point.y, point.z, out.lat, out.lon, out.alt);
        break;
      case ProjectorType::transverse_mercator:
        p.transverse_mercator->Reverse(p.info.origin.lon, point.x + p.offset_x, point.y + p.offset_y, out.lat, out.lon);
        break;
      case ProjectorType::local:
        fail("Local projector: the map has no geographic frame; ({}, {}) has no latitude/longitude", point.x, point.y);
    }
  } catch (const GeographicLib::GeographicErr& e) {
    fail("{} projector: cannot reverse-project ({}, {}): {}", type_name(p.info.type), point.x, point.y, e.what());
  }
  return out;
}

Projector utm_projector(const GeoPoint& origin) {
  ProjectorInfo info;
  info.type = ProjectorType::utm;
  info.origin = origin;
  return Projector(info);
}

namespace {

double required_number(const YAML::Node& parent, const char* key, const std::string& where, const std::string& name) {
  const YAML::Node value = parent[key];
  if (!value) fail("{}: {} needs '{}'", name, where, key);
  try {
    return value.as<double>();
  } catch (const YAML::Exception&) {
    fail("{}: {}.{} must be a number", name, where, key);
  }
}

GeoPoint read_origin(const YAML::Node& root, const std::string& name) {
  const YAML::Node origin = root["map_origin"];
  if (!origin || !origin.IsMap()) fail("{}: projector_type '{}' needs a map_origin map", name, root["projector_type"].Scalar());
  GeoPoint geo;
  geo.lat = required_number(origin, "latitude", "map_origin", name);
  geo.lon = required_number(origin, "longitude", "map_origin", name);
  geo.alt = origin["altitude"] ? required_number(origin, "altitude", "map_origin", name) : 0.0;
  if (std::abs(geo.lat) > 90.0 || std::abs(geo.lon) > 180.0)
    fail("{}: map_origin ({}, {}) is not a valid latitude/longitude", name, geo.lat, geo.lon);
  return geo;
}

}  // namespace

ProjectorInfo parse_projector_info(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    fail("{}: invalid YAML: {}", name, e.what());
  }
  if (!root.IsMap()) fail("{}: expected a map with 'projector_type'", name);
  const YAML::Node type_node = root["projector_type"];
  if (!type_node || !type_node.IsScalar()) fail("{}: missing 'projector_type'", name);
  const std::string type = type_node.Scalar();
  ProjectorInfo info;
  if (root["vertical_datum"] && root["vertical_datum"].IsScalar()) info.vertical_datum = root["vertical_datum"].Scalar();
  if (type == "MGRS") {
    info.type = ProjectorType::mgrs;
    const YAML::Node grid = root["mgrs_grid"];
    if (!grid || !grid.IsScalar() || grid.Scalar().empty()) fail("{}: projector_type MGRS needs 'mgrs_grid'", name);
    info.mgrs_grid = grid.Scalar();
  } else if (type == "LocalCartesianUTM") {
    info.type = ProjectorType::local_cartesian_utm;
    info.origin = read_origin(root, name);
  } else if (type == "LocalCartesian") {
    info.type = ProjectorType::local_cartesian;
    info.origin = read_origin(root, name);
  } else if (type == "TransverseMercator") {
    info.type = ProjectorType::transverse_mercator;
    info.origin = read_origin(root, name);
    // Autoware keeps scale_factor beside map_origin; accept it inside map_origin too.
    if (root["scale_factor"]) info.scale_factor = required_number(root, "scale_factor", "the file", name);
    else if (root["map_origin"]["scale_factor"])
      info.scale_factor = required_number(root["map_origin"], "scale_factor", "map_origin", name);
    if (!(info.scale_factor > 0.0)) fail("{}: scale_factor must be positive", name);
  } else if (type == "Local") {
    info.type = ProjectorType::local;
  } else {
    fail("{}: unknown projector_type '{}' (expected MGRS, LocalCartesianUTM, LocalCartesian, TransverseMercator or "
         "Local)",
         name, type);
  }
  return info;
}

ProjectorInfo load_projector_info(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) fail("{}: cannot open projector info", path.string());
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_projector_info(buffer.str(), path.string());
}

}  // namespace navee::nav
