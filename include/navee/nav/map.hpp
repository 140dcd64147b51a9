#pragma once
// The Lanelet2 map data model: the OSM primitives (nodes, ways, relations) exactly as they were read,
// and their Lanelet2 meaning (line strings, lanelets, areas, regulatory elements) with the attributes
// that navigation needs derived once at load time. Coordinates are map metres (x east, y north, z up)
// in the frame chosen by the loader (Autoware local_x/local_y, or a projection of lat/lon).
//
// Elements are stored in vectors in file order; lookups by id go through hash indices. A lanelet that
// cannot be built (missing bound, dangling reference, degenerate geometry) is skipped and recorded in
// `warnings` with its id, so a partly broken map still loads.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace navee::nav {

using Id = int64_t;

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

struct GeoPoint {
  double lat = 0.0;  // degrees
  double lon = 0.0;  // degrees
  double alt = 0.0;  // metres
};

// OSM tags of one element, in file order. Maps have a handful of tags per element, so a flat vector
// beats a tree: fewer allocations and a cache-friendly linear search.
class Attributes {
 public:
  // Sets key to value, replacing an earlier value of the same key (OSM keys are unique per element).
  void set(std::string key, std::string value);
  void reserve(size_t count) { items_.reserve(count); }
  [[nodiscard]] const std::string* find(std::string_view key) const;
  [[nodiscard]] bool contains(std::string_view key) const { return find(key) != nullptr; }
  // The value, or `fallback` when the key is absent.
  [[nodiscard]] std::string_view get(std::string_view key, std::string_view fallback = {}) const;
  // The value parsed as a number (leading number of e.g. "50 km/h"); nullopt when absent or not numeric.
  [[nodiscard]] std::optional<double> number(std::string_view key) const;
  // "yes"/"true"/"1" -> true, "no"/"false"/"0" -> false, anything else (or absent) -> nullopt.
  [[nodiscard]] std::optional<bool> boolean(std::string_view key) const;
  [[nodiscard]] const std::vector<std::pair<std::string, std::string>>& items() const { return items_; }
  [[nodiscard]] size_t size() const { return items_.size(); }
  [[nodiscard]] bool empty() const { return items_.empty(); }

 private:
  std::vector<std::pair<std::string, std::string>> items_;
};

// An OSM node. x, y, z are map metres; `geo` holds lat/lon/ele when the file gave lat/lon.
struct Node {
  Id id = 0;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  std::optional<GeoPoint> geo;
  Attributes attributes;  // every tag, local_x/local_y/ele included
};

// An OSM way = a Lanelet2 line string (or polygon when closed). `type`/`subtype` are the tags of the
// same names (empty when absent), copied out because routing and lookahead test them constantly.
struct Way {
  Id id = 0;
  std::vector<Id> nodes;  // node ids in file order; every id resolves (the loader drops dangling ones)
  std::string type;
  std::string subtype;
  Attributes attributes;
};

enum class MemberType { node, way, relation };

struct Member {
  MemberType type = MemberType::node;
  Id id = 0;
};

// Members of a relation grouped by role ("left", "right", "refers", "ref_line", "outer", ...).
using Roles = std::map<std::string, std::vector<Member>, std::less<>>;

// An OSM relation as read: all members (including dangling ones) and all tags.
struct Relation {
  Id id = 0;
  std::string type;     // tag "type": lanelet, multipolygon, regulatory_element, ...
  std::string subtype;  // tag "subtype" (empty when absent)
  Roles roles;
  Attributes attributes;
};

struct Lanelet {
  Id id = 0;
  Id left_bound = 0;   // way id
  Id right_bound = 0;  // way id
  // True when the way is used against its stored direction (Lanelet2's inverted line string): the
  // loader orients both bounds along the lanelet, so left_points/right_points read in driving order.
  bool left_inverted = false;
  bool right_inverted = false;
  std::vector<Point2> left_points;   // left bound in driving direction
  std::vector<Point2> right_points;  // right bound in driving direction
  std::vector<Point2> centerline;    // Lanelet2 centerline (or the `centerline` role way when given)
  double length = 0.0;               // metres along the centerline
  std::string subtype;               // "road" when the tag is absent (Lanelet2's default)
  std::string location;              // "urban", "nonurban", or empty
  std::string turn_direction;        // "left", "right", "straight" or empty
  bool one_way = true;               // Lanelet2 default for roads: yes
  std::optional<double> speed_limit_kmh;  // the lanelet's `speed_limit` tag, in km/h
  // Which participant classes may use the lanelet: Lanelet2's `participant:<class>` tags when present,
  // otherwise derived from subtype (road/highway/... -> vehicle; walkway/crosswalk -> pedestrian; ...).
  bool vehicle = false;
  bool pedestrian = false;
  bool bicycle = false;
  std::vector<Id> regulatory_elements;  // relation ids of its `regulatory_element` members that resolve
  Attributes attributes;
};

// A Lanelet2 area (relation type multipolygon or area). Rings are way ids; the polygon of each outer
// ring in map metres is assembled in order.
struct Area {
  Id id = 0;
  std::string subtype;
  std::vector<Id> outer;
  std::vector<Id> inner;
  std::vector<Point2> outer_polygon;  // the outer ways joined end to end
  std::vector<Id> regulatory_elements;
  Attributes attributes;
};

struct RegulatoryElement {
  Id id = 0;
  std::string subtype;  // traffic_light, right_of_way, crosswalk, detection_area, speed_limit, ...
  Roles roles;          // every member by role; dangling members are dropped with a warning
  Attributes attributes;

  // Members of a role (empty span when the role is absent).
  [[nodiscard]] std::span<const Member> role(std::string_view name) const;
};

struct Extent {
  double min_x = 0.0;
  double min_y = 0.0;
  double max_x = 0.0;
  double max_y = 0.0;
};

// One problem with one element: the element is skipped (or the reference dropped).
struct MapWarning {
  std::string kind;  // "node", "way", "relation", "lanelet", "area", "regulatory_element"
  Id id = 0;
  std::string message;
};

class LaneletMap {
 public:
  std::vector<Node> nodes;
  std::vector<Way> ways;
  std::vector<Relation> relations;
  std::vector<Lanelet> lanelets;
  std::vector<Area> areas;
  std::vector<RegulatoryElement> regulatory_elements;
  std::vector<MapWarning> warnings;
  Extent extent;  // bounding box of all nodes in map metres
  std::string source;  // file name (or buffer name) the map came from

  // nullptr when the id is unknown.
  [[nodiscard]] const Node* find_node(Id id) const;
  [[nodiscard]] const Way* find_way(Id id) const;
  [[nodiscard]] const Relation* find_relation(Id id) const;
  [[nodiscard]] const Lanelet* find_lanelet(Id id) const;
  [[nodiscard]] const Area* find_area(Id id) const;
  [[nodiscard]] const RegulatoryElement* find_regulatory_element(Id id) const;

  // Throw navee::Error naming the map and the id when it is unknown.
  [[nodiscard]] const Node& node(Id id) const;
  [[nodiscard]] const Way& way(Id id) const;
  [[nodiscard]] const Lanelet& lanelet(Id id) const;
  [[nodiscard]] const RegulatoryElement& regulatory_element(Id id) const;

  // The way's points in map metres (x, y), in stored order.
  [[nodiscard]] std::vector<Point2> way_points(Id way_id) const;

  // Lanelets that reference a regulatory element (inverse of Lanelet::regulatory_elements).
  [[nodiscard]] std::vector<Id> lanelets_referencing(Id regulatory_element_id) const;

  // Rebuilds the id indices and the extent; the loader calls it, and so must code that edits the vectors.
  // Ids are unique per vector (the loader drops later duplicates with a warning).
  void reindex();

 private:
  // Sorted (id, position) pairs: one allocation per kind instead of one per element, which matters
  // for maps with millions of nodes; lookups are a binary search.
  using Index = std::vector<std::pair<Id, size_t>>;
  Index node_index_;
  Index way_index_;
  Index relation_index_;
  Index lanelet_index_;
  Index area_index_;
  Index regulatory_element_index_;
  std::unordered_map<Id, std::vector<Id>> lanelets_by_regulatory_element_;
};

}  // namespace navee::nav
