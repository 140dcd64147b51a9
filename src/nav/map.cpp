// LaneletMap lookups and Attributes.

#include <navee/core/error.hpp>
#include <navee/nav/map.hpp>

#include <algorithm>
#include <charconv>
#include <limits>

namespace navee::nav {

void Attributes::set(std::string key, std::string value) {
  for (auto& [k, v] : items_) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  items_.emplace_back(std::move(key), std::move(value));
}

const std::string* Attributes::find(std::string_view key) const {
  for (const auto& [k, v] : items_) {
    if (k == key) return &v;
  }
  return nullptr;
}

std::string_view Attributes::get(std::string_view key, std::string_view fallback) const {
  const std::string* v = find(key);
  return v != nullptr ? std::string_view(*v) : fallback;
}

std::optional<double> Attributes::number(std::string_view key) const {
  const std::string* v = find(key);
  if (v == nullptr) return std::nullopt;
  std::string_view s = *v;
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc{} || end == s.data()) return std::nullopt;
  return value;
}

std::optional<bool> Attributes::boolean(std::string_view key) const {
  const std::string* v = find(key);
  if (v == nullptr) return std::nullopt;
  if (*v == "yes" || *v == "true" || *v == "1") return true;
  if (*v == "no" || *v == "false" || *v == "0") return false;
  return std::nullopt;
}

std::span<const Member> RegulatoryElement::role(std::string_view name) const {
  const auto it = roles.find(name);
  if (it == roles.end()) return {};
  return it->second;
}

namespace {

using Index = std::vector<std::pair<Id, size_t>>;

template <typename T>
void build_index(const std::vector<T>& items, Index& index) {
  index.clear();
  index.reserve(items.size());
  for (size_t i = 0; i < items.size(); ++i) index.emplace_back(items[i].id, i);
  std::sort(index.begin(), index.end());
}

template <typename T>
const T* lookup(const std::vector<T>& items, const Index& index, Id id) {
  const auto it = std::lower_bound(index.begin(), index.end(), id,
                                   [](const std::pair<Id, size_t>& entry, Id key) { return entry.first < key; });
  return it == index.end() || it->first != id ? nullptr : &items[it->second];
}

}  // namespace

void LaneletMap::reindex() {
  build_index(nodes, node_index_);
  build_index(ways, way_index_);
  build_index(relations, relation_index_);
  build_index(lanelets, lanelet_index_);
  build_index(areas, area_index_);
  build_index(regulatory_elements, regulatory_element_index_);
  lanelets_by_regulatory_element_.clear();
  for (const Lanelet& ll : lanelets) {
    for (Id reg : ll.regulatory_elements) lanelets_by_regulatory_element_[reg].push_back(ll.id);
  }
  extent = {};
  if (!nodes.empty()) {
    extent = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
              -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (const Node& n : nodes) {
      extent.min_x = std::min(extent.min_x, n.x);
      extent.min_y = std::min(extent.min_y, n.y);
      extent.max_x = std::max(extent.max_x, n.x);
      extent.max_y = std::max(extent.max_y, n.y);
    }
  }
}

const Node* LaneletMap::find_node(Id id) const { return lookup(nodes, node_index_, id); }
const Way* LaneletMap::find_way(Id id) const { return lookup(ways, way_index_, id); }
const Relation* LaneletMap::find_relation(Id id) const { return lookup(relations, relation_index_, id); }
const Lanelet* LaneletMap::find_lanelet(Id id) const { return lookup(lanelets, lanelet_index_, id); }
const Area* LaneletMap::find_area(Id id) const { return lookup(areas, area_index_, id); }
const RegulatoryElement* LaneletMap::find_regulatory_element(Id id) const {
  return lookup(regulatory_elements, regulatory_element_index_, id);
}

const Node& LaneletMap::node(Id id) const {
  if (const Node* n = find_node(id)) return *n;
  fail("{}: no node with id {}", source, id);
}
const Way& LaneletMap::way(Id id) const {
  if (const Way* w = find_way(id)) return *w;
  fail("{}: no way with id {}", source, id);
}
const Lanelet& LaneletMap::lanelet(Id id) const {
  if (const Lanelet* l = find_lanelet(id)) return *l;
  fail("{}: no lanelet with id {}", source, id);
}
const RegulatoryElement& LaneletMap::regulatory_element(Id id) const {
  if (const RegulatoryElement* r = find_regulatory_element(id)) return *r;
  fail("{}: no regulatory element with id {}", source, id);
}

std::vector<Point2> LaneletMap::way_points(Id way_id) const {
  const Way& w = way(way_id);
  std::vector<Point2> points;
  points.reserve(w.nodes.size());
  for (Id n : w.nodes) {
    if (const Node* node = find_node(n)) points.push_back({node->x, node->y});
  }
  return points;
}

std::vector<Id> LaneletMap::lanelets_referencing(Id regulatory_element_id) const {
  const auto it = lanelets_by_regulatory_element_.find(regulatory_element_id);
  return it == lanelets_by_regulatory_element_.end() ? std::vector<Id>{} : it->second;
}

}  // namespace navee::nav
