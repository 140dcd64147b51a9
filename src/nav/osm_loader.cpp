// First loader pass: OSM XML (pugixml) -> nodes, ways, relations in map metres.

#include <navee/core/error.hpp>
#include <navee/nav/osm_loader.hpp>

#include "nav/osm_build.hpp"

#include <pugixml.hpp>

#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>
#include <algorithm>
#include <vector>

namespace navee::nav {
namespace {

std::optional<Id> parse_id(const char* text) {
  const size_t n = std::strlen(text);
  Id value = 0;
  const auto [end, ec] = std::from_chars(text, text + n, value);
  if (ec != std::errc{} || end != text + n || n == 0) return std::nullopt;
  return value;
}

std::optional<double> parse_double(const char* text) {
  const size_t n = std::strlen(text);
  const char* begin = text;
  if (n > 0 && *begin == '+') ++begin;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(begin, text + n, value);
  if (ec != std::errc{} || end != text + n || begin == text + n || !std::isfinite(value)) return std::nullopt;
  return value;
}

Attributes read_tags(const pugi::xml_node& element) {
  Attributes attributes;
  // One allocation per element instead of a growing vector: maps carry millions of tagged nodes.
  size_t count = 0;
  for (const pugi::xml_node tag : element.children("tag")) count += tag ? 1 : 0;
  attributes.reserve(count);
  for (const pugi::xml_node tag : element.children("tag")) {
    const pugi::xml_attribute k = tag.attribute("k");
    if (!k) continue;
    attributes.set(k.value(), tag.attribute("v").value());
  }
  return attributes;
}

// Chooses node positions: local_x/local_y when present, else the projector (built on first need).
class NodePlacer {
 public:
  explicit NodePlacer(const LoadOptions& options) : options_(options) {}

  // False when the node cannot be placed (message set).
  bool place(Node& node, std::string& message) {
    const std::optional<double> ele = node.attributes.number("ele");
    if (ele) node.z = *ele;
    if (options_.prefer_local_xy || !node.geo) {
      const auto lx = node.attributes.number("local_x");
      const auto ly = node.attributes.number("local_y");
      if (lx && ly && std::isfinite(*lx) && std::isfinite(*ly)) {
        node.x = *lx;
        node.y = *ly;
        return true;
      }
    }
    if (!node.geo) {
      message = "has neither lat/lon nor local_x/local_y";
      return false;
    }
    if (ele) node.geo->alt = *ele;
    try {
      const Projector& p = projector(*node.geo);
      const auto xyz = p.forward(*node.geo);
      node.x = xyz.x;
      node.y = xyz.y;
      if (!ele && p.info().type == ProjectorType::local_cartesian) node.z = xyz.z;
    } catch (const Error& e) {
      message = e.what();
      return false;
    }
    return true;
  }

 private:
  const Projector& projector(const GeoPoint& first) {
    if (!projector_) {
      if (options_.projector) projector_.emplace(*options_.projector);
      else projector_.emplace(utm_projector(options_.origin ? *options_.origin : GeoPoint{first.lat, first.lon, 0.0}));
    }
    return *projector_;
  }

  const LoadOptions& options_;
  std::optional<Projector> projector_;
};

void read_nodes(const pugi::xml_node& root, const LoadOptions& options, LaneletMap& map) {
  NodePlacer placer(options);
  for (const pugi::xml_node element : root.children("node")) {
    const auto id = parse_id(element.attribute("id").value());
    if (!id) {
      map.warnings.push_back({"node", 0, fmt::format("node with invalid id '{}' skipped", element.attribute("id").value())});
      continue;
    }
    Node node;
    node.id = *id;
    node.attributes = read_tags(element);
    const pugi::xml_attribute lat = element.attribute("lat");
    const pugi::xml_attribute lon = element.attribute("lon");
    if (lat && lon) {
      const auto la = parse_double(lat.value());
      const auto lo = parse_double(lon.value());
      if (la && lo && std::abs(*la) <= 90.0 && std::abs(*lo) <= 180.0) node.geo = GeoPoint{*la, *lo, 0.0};
      else map.warnings.push_back({"node", *id, fmt::format("invalid lat/lon '{}', '{}' ignored", lat.value(), lon.value())});
    }
    std::string message;
    if (!placer.place(node, message)) {
      map.warnings.push_back({"node", *id, message + "; skipped"});
      continue;
    }
    map.nodes.push_back(std::move(node));
  }
}

void read_ways(const pugi::xml_node& root, LaneletMap& map) {
  for (const pugi::xml_node element : root.children("way")) {
    const auto id = parse_id(element.attribute("id").value());
    if (!id) {
      map.warnings.push_back({"way", 0, fmt::format("way with invalid id '{}' skipped", element.attribute("id").value())});
      continue;
    }
    Way way;
    way.id = *id;
    for (const pugi::xml_node nd : element.children("nd")) {
      const auto ref = parse_id(nd.attribute("ref").value());
      if (!ref || map.find_node(*ref) == nullptr) {
        map.warnings.push_back({"way", *id, fmt::format("references missing node {}; reference dropped", nd.attribute("ref").value())});
        continue;
      }
      way.nodes.push_back(*ref);
    }
    if (way.nodes.empty()) {
      map.warnings.push_back({"way", *id, "has no nodes; skipped"});
      continue;
    }
    if (way.nodes.size() == 1) map.warnings.push_back({"way", *id, "has only one node (degenerate line string)"});
    way.attributes = read_tags(element);
    way.type = way.attributes.get("type");
    way.subtype = way.attributes.get("subtype");
    map.ways.push_back(std::move(way));
  }
}

void read_relations(const pugi::xml_node& root, LaneletMap& map) {
  for (const pugi::xml_node element : root.children("relation")) {
    const auto id = parse_id(element.attribute("id").value());
    if (!id) {
      map.warnings.push_back({"relation", 0, fmt::format("relation with invalid id '{}' skipped", element.attribute("id").value())});
      continue;
    }
    Relation relation;
    relation.id = *id;
    for (const pugi::xml_node m : element.children("member")) {
      const std::string_view type = m.attribute("type").value();
      const auto ref = parse_id(m.attribute("ref").value());
      Member member;
      if (type == "node") member.type = MemberType::node;
      else if (type == "way") member.type = MemberType::way;
      else if (type == "relation") member.type = MemberType::relation;
      else {
        map.warnings.push_back({"relation", *id, fmt::format("member with unknown type '{}' dropped", type)});
        continue;
      }
      if (!ref) {
        map.warnings.push_back({"relation", *id, fmt::format("member with invalid ref '{}' dropped", m.attribute("ref").value())});
        continue;
      }
      member.id = *ref;
      relation.roles[m.attribute("role").value()].push_back(member);
    }
    relation.attributes = read_tags(element);
    relation.type = relation.attributes.get("type");
    relation.subtype = relation.attributes.get("subtype");
    map.relations.push_back(std::move(relation));
  }
}

// Keeps the first element of each id (file order) and warns about the others. Sorting positions by id
// finds them without a hash set of every id.
template <typename T>
void drop_duplicates(std::vector<T>& items, const char* kind, LaneletMap& map) {
  std::vector<std::pair<Id, size_t>> order(items.size());
  for (size_t i = 0; i < items.size(); ++i) order[i] = {items[i].id, i};
  std::sort(order.begin(), order.end());
  std::vector<bool> drop(items.size(), false);
  bool any = false;
  for (size_t i = 1; i < order.size(); ++i) {
    if (order[i].first != order[i - 1].first) continue;
    drop[order[i].second] = true;
    any = true;
    map.warnings.push_back({kind, order[i].first, fmt::format("duplicate {} id; later definition skipped", kind)});
  }
  if (!any) return;
  size_t kept = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    if (drop[i]) continue;
    if (kept != i) items[kept] = std::move(items[i]);  // never self-move: it would empty the element
    ++kept;
  }
  items.resize(kept);
}

LaneletMap load_document(const pugi::xml_document& doc, const LoadOptions& options, std::string source) {
  const pugi::xml_node root = doc.child("osm");
  if (!root) fail("{}: not an OSM file (no <osm> root element)", source);
  LaneletMap map;
  map.source = std::move(source);
  read_nodes(root, options, map);
  drop_duplicates(map.nodes, "node", map);
  map.reindex();
  read_ways(root, map);
  drop_duplicates(map.ways, "way", map);
  read_relations(root, map);
  drop_duplicates(map.relations, "relation", map);
  map.reindex();
  detail::build_lanelet_layers(map);
  map.reindex();
  return map;
}

// Entities and CDATA as usual; no end-of-line or attribute-whitespace normalisation, which OSM maps do
// not need and which costs a pass over every value of a large file.
constexpr unsigned kParseOptions = pugi::parse_cdata | pugi::parse_escapes;

[[noreturn]] void xml_error(const std::string& source, const pugi::xml_parse_result& result) {
  fail("{}: malformed XML at byte offset {}: {}", source, static_cast<long long>(result.offset), result.description());
}

}  // namespace

LaneletMap load_file(const std::filesystem::path& path, const LoadOptions& options) {
  pugi::xml_document doc;
  const pugi::xml_parse_result result = doc.load_file(path.c_str(), kParseOptions);
  if (result.status == pugi::status_file_not_found || result.status == pugi::status_io_error)
    fail("{}: cannot read map file: {}", path.string(), result.description());
  if (!result) xml_error(path.string(), result);
  return load_document(doc, options, path.string());
}

LaneletMap load_buffer(std::string_view xml, const LoadOptions& options, std::string_view source_name) {
  pugi::xml_document doc;
  const pugi::xml_parse_result result = doc.load_buffer(xml.data(), xml.size(), kParseOptions);
  if (!result) xml_error(std::string(source_name), result);
  return load_document(doc, options, std::string(source_name));
}

}  // namespace navee::nav
