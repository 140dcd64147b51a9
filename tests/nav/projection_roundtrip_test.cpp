// Projections: Autoware projector-info parsing, GeographicLib round trips, the Autoware map's own
// local_x/local_y against its lat/lon (MGRS), and Lanelet2's UtmProjector convention.

#include <navee/core/error.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/projection.hpp>

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/MGRS.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include <cmath>

namespace nav = navee::nav;

namespace {
using navee::test::kAutowareMap;
using navee::test::kLanelet2Map;

void expect_round_trip(const nav::Projector& p, const nav::GeoPoint& geo) {
  const auto xyz = p.forward(geo);
  const nav::GeoPoint back = p.reverse(xyz);
  EXPECT_NEAR(back.lat, geo.lat, 1e-9);
  EXPECT_NEAR(back.lon, geo.lon, 1e-9);
}
}  // namespace

TEST(NavProjection, ParsesEveryAutowareProjectorType) {
  auto mgrs = nav::parse_projector_info("projector_type: MGRS\nvertical_datum: WGS84\nmgrs_grid: 54SUE\n");
  EXPECT_EQ(mgrs.type, nav::ProjectorType::mgrs);
  EXPECT_EQ(mgrs.mgrs_grid, "54SUE");
  EXPECT_EQ(mgrs.vertical_datum, "WGS84");
  auto lcu = nav::parse_projector_info(
      "projector_type: LocalCartesianUTM\nmap_origin:\n  latitude: 35.9\n  longitude: 139.9\n  altitude: 20.5\n");
  EXPECT_EQ(lcu.type, nav::ProjectorType::local_cartesian_utm);
  EXPECT_DOUBLE_EQ(lcu.origin.lat, 35.9);
  EXPECT_DOUBLE_EQ(lcu.origin.alt, 20.5);
  auto lc = nav::parse_projector_info("projector_type: LocalCartesian\nmap_origin: {latitude: 49, longitude: 8.4}\n");
  EXPECT_EQ(lc.type, nav::ProjectorType::local_cartesian);
  EXPECT_DOUBLE_EQ(lc.origin.alt, 0.0);
  auto tm = nav::parse_projector_info(
      "projector_type: TransverseMercator\nscale_factor: 0.9999\nmap_origin: {latitude: 49, longitude: 8.4}\n");
  EXPECT_EQ(tm.type, nav::ProjectorType::transverse_mercator);
  EXPECT_DOUBLE_EQ(tm.scale_factor, 0.9999);
  EXPECT_EQ(nav::parse_projector_info("projector_type: Local\n").type, nav::ProjectorType::local);
}

TEST(NavProjection, BadProjectorInfoNamesTheField) {
  auto expect_error = [](const std::string& yaml, const std::string& fragment) {
    try {
      (void)nav::parse_projector_info(yaml, "pinfo.yaml");
      ADD_FAILURE() << "expected an error for " << yaml;
    } catch (const navee::Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("pinfo.yaml"), std::string::npos) << e.what();
    }
  };
  expect_error("projector_type: MGRS\n", "mgrs_grid");
  expect_error("projector_type: LocalCartesianUTM\n", "map_origin");
  expect_error("projector_type: LocalCartesian\nmap_origin: {latitude: 1}\n", "longitude");
  expect_error("projector_type: Mercator\n", "Mercator");
  expect_error("foo: [1, 2\n", "YAML");
  expect_error("42\n", "projector_type");
  EXPECT_THROW((void)nav::load_projector_info("/nonexistent/map_projector_info.yaml"), navee::Error);
  nav::ProjectorInfo bad_grid;
  bad_grid.type = nav::ProjectorType::mgrs;
  bad_grid.mgrs_grid = "ZZZZZ";
  EXPECT_THROW(nav::Projector{bad_grid}, navee::Error);
}

TEST(NavProjection, RoundTripsForEveryType) {
  const nav::GeoPoint origin{49.0056, 8.4165, 110.0};
  const nav::GeoPoint p{49.0091, 8.4210, 115.0};
  nav::ProjectorInfo info;
  info.origin = origin;
  for (auto type : {nav::ProjectorType::local_cartesian_utm, nav::ProjectorType::local_cartesian,
                    nav::ProjectorType::transverse_mercator, nav::ProjectorType::utm}) {
    info.type = type;
    expect_round_trip(nav::Projector(info), p);
  }
  info.type = nav::ProjectorType::mgrs;
  info.mgrs_grid = "32UMV";
  expect_round_trip(nav::Projector(info), p);
  info.type = nav::ProjectorType::local;
  EXPECT_THROW((void)nav::Projector(info).forward(p), navee::Error);
}

TEST(NavProjection, AgreesWithGeographicLib) {
  const nav::GeoPoint origin{49.0056, 8.4165, 110.0};
  const nav::GeoPoint p{49.0091, 8.4210, 115.0};
  int zone = 0;
  bool northp = false;
  double ox = 0, oy = 0, px = 0, py = 0;
  GeographicLib::UTMUPS::Forward(origin.lat, origin.lon, zone, northp, ox, oy);
  GeographicLib::UTMUPS::Forward(p.lat, p.lon, zone, northp, px, py);
  const auto utm = nav::utm_projector(origin).forward(p);
  EXPECT_NEAR(utm.x, px - ox, 1e-6);
  EXPECT_NEAR(utm.y, py - oy, 1e-6);

  GeographicLib::LocalCartesian lc(origin.lat, origin.lon, origin.alt);
  double ex = 0, ey = 0, ez = 0;
  lc.Forward(p.lat, p.lon, p.alt, ex, ey, ez);
  nav::ProjectorInfo info;
  info.type = nav::ProjectorType::local_cartesian;
  info.origin = origin;
  const auto enu = nav::Projector(info).forward(p);
  EXPECT_NEAR(enu.x, ex, 1e-6);
  EXPECT_NEAR(enu.z, ez, 1e-6);

  // Transverse Mercator about a UTM central meridian with k0 = 0.9996 is UTM: differences must agree.
  info.type = nav::ProjectorType::transverse_mercator;
  info.origin = {49.0, 9.0, 0.0};  // zone 32's central meridian
  info.scale_factor = 0.9996;
  const nav::Projector tm(info);
  const auto a = tm.forward(p);
  const auto b = tm.forward(origin);
  EXPECT_NEAR(a.x - b.x, px - ox, 1e-6);
  EXPECT_NEAR(a.y - b.y, py - oy, 1e-6);
}

TEST(NavProjection, AutowareLocalXYIsMgrs) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const nav::LaneletMap map = nav::load_file(navee::test::shared_path(kAutowareMap));
  ASSERT_TRUE(map.nodes.front().geo.has_value());
  // The map's grid, from GeographicLib's MGRS of its first node (5 characters = the 100 km square).
  int zone = 0;
  bool northp = false;
  double x = 0, y = 0;
  const auto& g = *map.nodes.front().geo;
  GeographicLib::UTMUPS::Forward(g.lat, g.lon, zone, northp, x, y);
  std::string code;
  GeographicLib::MGRS::Forward(zone, northp, x, y, g.lat, 0, code);
  EXPECT_EQ(code, "54SVE");  // Kashiwa, Japan
  nav::ProjectorInfo info;
  info.type = nav::ProjectorType::mgrs;
  info.mgrs_grid = code;
  const nav::Projector mgrs(info);
  double worst = 0.0;
  for (const nav::Node& n : map.nodes) {
    ASSERT_TRUE(n.geo.has_value()) << n.id;
    const auto p = mgrs.forward(*n.geo);
    worst = std::max(worst, std::hypot(p.x - n.x, p.y - n.y));
  }
  EXPECT_LT(worst, 0.05) << "local_x/local_y vs MGRS-projected lat/lon, metres";

  // Loading with the projector instead of the tags gives the same positions.
  nav::LoadOptions options;
  options.projector = info;
  options.prefer_local_xy = false;
  const nav::LaneletMap projected = nav::load_file(navee::test::shared_path(kAutowareMap), options);
  ASSERT_EQ(projected.nodes.size(), map.nodes.size());
  for (size_t i = 0; i < map.nodes.size(); ++i) {
    EXPECT_NEAR(projected.nodes[i].x, map.nodes[i].x, 0.05);
    EXPECT_NEAR(projected.nodes[i].y, map.nodes[i].y, 0.05);
  }
}

TEST(NavProjection, PlainLanelet2MapUsesUtmAboutTheOrigin) {
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  const auto path = navee::test::shared_path(kLanelet2Map);
  const nav::LaneletMap first = nav::load_file(path);
  const nav::GeoPoint origin{49.0, 8.4, 0.0};
  nav::LoadOptions options;
  options.origin = origin;
  const nav::LaneletMap given = nav::load_file(path, options);
  int zone = 0;
  bool northp = false;
  double ox = 0, oy = 0;
  GeographicLib::UTMUPS::Forward(origin.lat, origin.lon, zone, northp, ox, oy);
  for (size_t i = 0; i < given.nodes.size(); i += 97) {
    const auto& n = given.nodes[i];
    double x = 0, y = 0;
    GeographicLib::UTMUPS::Forward(n.geo->lat, n.geo->lon, zone, northp, x, y);
    EXPECT_NEAR(n.x, x - ox, 1e-6);
    EXPECT_NEAR(n.y, y - oy, 1e-6);
    // Same map, other origin: a pure translation.
    EXPECT_NEAR(n.x - given.nodes[0].x, first.nodes[i].x - first.nodes[0].x, 1e-6);
  }
  // A reverse projection of a map point gives back the file's lat/lon.
  const nav::Projector p = nav::utm_projector(origin);
  const auto geo = p.reverse({given.nodes[5].x, given.nodes[5].y, 0.0});
  EXPECT_NEAR(geo.lat, given.nodes[5].geo->lat, 1e-9);
  EXPECT_NEAR(geo.lon, given.nodes[5].geo->lon, 1e-9);
}
