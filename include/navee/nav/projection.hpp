#pragma once
// Map projections (GeographicLib), chosen like Autoware's map_projector_info.yaml, plus Lanelet2's
// UtmProjector convention for plain Lanelet2 maps: UTM in the zone of an origin, with the origin's
// easting/northing subtracted so map coordinates stay small.

#include <navee/nav/map.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace navee::nav {

enum class ProjectorType {
  mgrs,                 // Autoware "MGRS": x, y inside the 100 km square named by `mgrs_grid`
  local_cartesian_utm,  // Autoware "LocalCartesianUTM": UTM, minus the UTM coordinates of map_origin
  local_cartesian,      // Autoware "LocalCartesian": ENU tangent plane at map_origin (GeographicLib)
  transverse_mercator,  // Autoware "TransverseMercator": TM about map_origin's longitude, scale_factor
  utm,                  // Lanelet2 UtmProjector: UTM in the origin's zone, minus the origin's UTM
  local,                // Autoware "Local": no geographic frame; only local_x/local_y
};

struct ProjectorInfo {
  ProjectorType type = ProjectorType::local;
  std::string mgrs_grid;   // e.g. "54SUE" (MGRS only)
  GeoPoint origin;         // map_origin (LocalCartesianUTM, LocalCartesian, TransverseMercator, utm)
  double scale_factor = 0.9996;  // TransverseMercator only
  std::string vertical_datum;    // kept for reference (e.g. WGS84); heights are not converted
};

// Parses an Autoware map_projector_info.yaml; errors name the file and the field.
ProjectorInfo load_projector_info(const std::filesystem::path& path);
ProjectorInfo parse_projector_info(const std::string& yaml_text, const std::string& name = "<yaml>");

// Projects between WGS84 and map metres. Copyable (shares its immutable GeographicLib state).
class Projector {
 public:
  explicit Projector(const ProjectorInfo& info);

  [[nodiscard]] const ProjectorInfo& info() const;
  [[nodiscard]] bool is_geographic() const;  // false for `local`

  // lat/lon/alt -> map x, y, z. Throws navee::Error for `local` or coordinates outside the projection.
  struct MapPoint {
    double x = 0.0;
    double y = 0.0;
    double z = 0.0;
  };
  [[nodiscard]] MapPoint forward(const GeoPoint& geo) const;
  [[nodiscard]] GeoPoint reverse(const MapPoint& point) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// Lanelet2 UtmProjector with its origin (what plain Lanelet2 maps are loaded with).
Projector utm_projector(const GeoPoint& origin);

}  // namespace navee::nav
