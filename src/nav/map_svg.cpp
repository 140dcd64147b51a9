// SVG of a replayed drive. Coordinates are transformed to pixels here (not with an SVG transform) so that
// text is never mirrored and stroke widths stay in pixels whatever the map's size.

#include <navee/nav/geometry.hpp>
#include <navee/core/svg_chart.hpp>
#include <navee/nav/map_svg.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

namespace navee::nav {
namespace {

constexpr const char* kDefaultColour = "#5d6d7e";
constexpr const char* kPalette[] = {"#e74c3c", "#f39c12", "#8e44ad", "#16a085", "#2980b9", "#d35400", "#27ae60"};

// Map metres -> pixels, north up.
struct Frame {
  double min_x = 0.0;
  double max_y = 0.0;
  double scale = 1.0;  // px per metre
  double left = 0.0;
  double top = 0.0;
  [[nodiscard]] double px(double x) const { return left + (x - min_x) * scale; }
  [[nodiscard]] double py(double y) const { return top + (max_y - y) * scale; }
};

struct Box {
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    min_x = std::min(min_x, x);
    min_y = std::min(min_y, y);
    max_x = std::max(max_x, x);
    max_y = std::max(max_y, y);
  }
  [[nodiscard]] bool empty() const { return !(min_x <= max_x); }
};

std::string points_attr(const Frame& f, std::span<const Point2> pts) {
  std::string s;
  for (const Point2& p : pts) s += fmt::format("{:.1f},{:.1f} ", f.px(p.x), f.py(p.y));
  if (!s.empty()) s.pop_back();
  return s;
}

// 1, 2 or 5 times a power of ten: the longest such bar not wider than max_m.
double nice_length(double max_m) {
  if (!(max_m > 0.0)) return 1.0;
  double best = 0.0;
  for (double p = std::pow(10.0, std::floor(std::log10(max_m)) - 1.0); p <= max_m * 10.0; p *= 10.0) {
    for (const double m : {1.0, 2.0, 5.0}) {
      if (m * p <= max_m) best = std::max(best, m * p);
    }
  }
  return best > 0.0 ? best : max_m;
}

struct Marker {
  const char* letter;
  const char* fill;
  const char* label;
};

Marker marker_of(EventKind kind) {
  switch (kind) {
    case EventKind::traffic_light: return {"T", "#c0392b", "traffic light (stop line)"};
    case EventKind::crosswalk: return {"C", "#d4a017", "crosswalk entry"};
    case EventKind::intersection: return {"I", "#6c3483", "intersection lanelet start"};
    case EventKind::stop_line: return {"S", "#1b2631", "stop line"};
    case EventKind::speed_limit_change: return {"V", "#1e8449", "speed-limit change"};
    case EventKind::end_of_route: return {"E", "#000000", "end of route"};
  }
  return {"?", "#000000", "event"};
}

void draw_marker(std::string& svg, double x, double y, const Marker& m) {
  svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="8" fill="{}" stroke="#ffffff" stroke-width="1.5"/>)", x, y, m.fill);
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="10" font-weight="bold" fill="#ffffff" text-anchor="middle">{}</text>)",
                     x, y + 3.5, m.letter);
  svg += "\n";
}

}  // namespace

std::string context_colour(const SceneContextRules& rules, const std::string& context) {
  for (size_t i = 0; i < rules.contexts.size(); ++i) {
    if (rules.contexts[i].name == context) return kPalette[i % std::size(kPalette)];
  }
  return kDefaultColour;
}

std::string render_map_svg(const LaneletMap& map, const RouteLookahead& lookahead, const ReplayResult& replay,
                           const SceneContextRules& rules, const MapSvgOptions& options) {
  Box box;
  for (const Lanelet& ll : map.lanelets) {
    for (const Point2& p : ll.left_points) box.add(p.x, p.y);
    for (const Point2& p : ll.right_points) box.add(p.x, p.y);
  }
  for (const ReplaySample& s : replay.samples) box.add(s.pose.x, s.pose.y);
  for (const MapSvgMarker& m : options.markers) box.add(m.x, m.y);
  if (box.empty()) box.add(0.0, 0.0);
  const double span_x = std::max(box.max_x - box.min_x, 1.0);
  const double span_y = std::max(box.max_y - box.min_y, 1.0);
  const double scale = options.drawing_px / std::max(span_x, span_y);
  const double title_px = 34.0;
  Frame f{box.min_x, box.max_y, scale, options.margin_px, options.margin_px + title_px};
  const double draw_w = span_x * scale;
  const double draw_h = span_y * scale;
  const double width = options.margin_px * 2 + draw_w + options.legend_px;
  const double height = std::max(options.margin_px * 2 + title_px + draw_h + 40.0, 520.0);

  std::string svg;
  svg += fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" width="{:.0f}" height="{:.0f}" viewBox="0 0 {:.0f} {:.0f}" font-family="sans-serif">)",
                     width, height, width, height);
  svg += "\n";
  svg += R"svg(<defs><pattern id="zebra" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)">)svg"
         R"(<rect width="6" height="6" fill="#fff6c2"/><rect width="3" height="6" fill="#e2c044"/></pattern></defs>)";
  svg += "\n";
  svg += fmt::format(R"(<rect x="0" y="0" width="{:.0f}" height="{:.0f}" fill="#ffffff"/>)", width, height);
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="16" fill="#222">{}</text>)", options.margin_px,
                     options.margin_px + 8.0, xml_escape(options.title));
  svg += "\n";

  // Lanelets, then crosswalks over them.
  svg += R"(<g id="lanelets" fill="#e9e9e9" stroke="#c4c4c4" stroke-width="0.8">)";
  svg += "\n";
  for (const Lanelet& ll : map.lanelets) {
    if (ll.subtype == "crosswalk") continue;
    svg += fmt::format(R"(<polygon points="{}"/>)", points_attr(f, lanelet_polygon(ll)));
    svg += "\n";
  }
  svg += "</g>\n";
  svg += R"svg(<g id="crosswalks" fill="url(#zebra)" stroke="#b7950b" stroke-width="1">)svg";
  svg += "\n";
  for (const Lanelet& ll : map.lanelets) {
    if (ll.subtype != "crosswalk") continue;
    svg += fmt::format(R"(<polygon points="{}"/>)", points_attr(f, lanelet_polygon(ll)));
    svg += "\n";
  }
  svg += "</g>\n";

  // Stop lines and traffic-light housings.
  svg += R"(<g id="stop_lines" fill="none" stroke="#111111" stroke-width="3" stroke-linecap="butt">)";
  svg += "\n";
  for (const Way& w : map.ways) {
    if (w.type != "stop_line") continue;
    svg += fmt::format(R"(<polyline points="{}"/>)", points_attr(f, map.way_points(w.id)));
    svg += "\n";
  }
  svg += "</g>\n";
  svg += R"(<g id="traffic_lights" fill="none" stroke="#2c3e50" stroke-width="5" stroke-linecap="round">)";
  svg += "\n";
  for (const Way& w : map.ways) {
    if (w.type != "traffic_light") continue;
    svg += fmt::format(R"(<polyline points="{}"/>)", points_attr(f, map.way_points(w.id)));
    svg += "\n";
  }
  svg += "</g>\n";

  // The route: its lanelets' centerlines, wide and translucent under the trajectory.
  svg += R"(<g id="route" fill="none" stroke="#2e86de" stroke-opacity="0.35" stroke-width="12" stroke-linecap="round" stroke-linejoin="round">)";
  svg += "\n";
  for (const Id id : lookahead.lanelets()) {
    svg += fmt::format(R"(<polyline points="{}"/>)", points_attr(f, map.lanelet(id).centerline));
    svg += "\n";
  }
  svg += "</g>\n";

  // The trajectory, one polyline per context segment (each starts at the previous segment's last point so
  // that the line is continuous).
  svg += R"(<g id="trajectory" fill="none" stroke-width="4" stroke-linecap="round" stroke-linejoin="round">)";
  svg += "\n";
  for (const ContextSegment& seg : replay.segments) {
    std::vector<Point2> pts;
    const size_t first = seg.first_sample == 0 ? 0 : seg.first_sample - 1;
    for (size_t i = first; i <= seg.last_sample && i < replay.samples.size(); ++i) {
      pts.push_back(Point2{replay.samples[i].pose.x, replay.samples[i].pose.y});
    }
    if (pts.size() == 1) pts.push_back(pts.front());
    svg += fmt::format(R"(<polyline data-context="{}" stroke="{}" points="{}"/>)", xml_escape(seg.context),
                       context_colour(rules, seg.context), points_attr(f, pts));
    svg += "\n";
  }
  if (!replay.samples.empty()) {
    const auto& a = replay.samples.front().pose;
    const auto& b = replay.samples.back().pose;
    svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="6" fill="#27ae60" stroke="#ffffff" stroke-width="1.5"/>)", f.px(a.x), f.py(a.y));
    svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="11" height="11" fill="#000000" stroke="#ffffff" stroke-width="1.5"/>)",
                       f.px(b.x) - 5.5, f.py(b.y) - 5.5);
    svg += "\n";
  }
  svg += "</g>\n";

  // Caller's markers over the trajectory (no group at all without them: the picture stays as it was).
  if (!options.markers.empty()) {
    svg += R"(<g id="markers">)";
    svg += "\n";
    for (const MapSvgMarker& m : options.markers) {
      if (!std::isfinite(m.x) || !std::isfinite(m.y)) continue;
      svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="4" fill="{}" stroke="{}" stroke-width="{}">)", f.px(m.x),
                         f.py(m.y), xml_escape(m.colour), m.outlined ? "#e00000" : "#ffffff", m.outlined ? "2" : "0.8");
      if (!m.title.empty()) svg += "<title>" + xml_escape(m.title) + "</title>";
      svg += "</circle>\n";
    }
    svg += "</g>\n";
  }

  // The route's events.
  svg += R"(<g id="events">)";
  svg += "\n";
  std::vector<Point2> placed;  // markers of events at one place (a stop line at a junction's start) side by side
  for (const RouteEvent& e : lookahead.events()) {
    if (e.kind == EventKind::end_of_route) continue;  // the trajectory's end marker sits there
    const Point2 at{f.px(e.x), f.py(e.y)};
    const auto stacked = std::count_if(placed.begin(), placed.end(), [&](Point2 q) { return distance(q, at) < 10.0; });
    placed.push_back(at);
    const double shift = 17.0 * static_cast<double>(stacked);
    if (shift > 0.0) {
      svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#555" stroke-width="1"/>)", at.x, at.y,
                         at.x + shift, at.y - shift);
    }
    draw_marker(svg, at.x + shift, at.y - shift, marker_of(e.kind));
  }
  svg += "</g>\n";

  // North arrow and scale bar, bottom left of the drawing.
  const double base_y = f.top + draw_h + 28.0;
  const double bar_m = nice_length(160.0 / scale);
  const double bar_px = bar_m * scale;
  svg += R"(<g id="scale_bar" stroke="#222" stroke-width="2" fill="#222" font-size="12">)";
  svg += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{2:.1f}" y2="{1:.1f}"/><line x1="{0:.1f}" y1="{3:.1f}" x2="{0:.1f}" y2="{4:.1f}"/><line x1="{2:.1f}" y1="{3:.1f}" x2="{2:.1f}" y2="{4:.1f}"/>)",
                     f.left, base_y, f.left + bar_px, base_y - 5.0, base_y + 5.0);
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" stroke="none" text-anchor="middle">{:g} m</text>)", f.left + bar_px / 2,
                     base_y - 8.0, bar_m);
  svg += "</g>\n";
  const double nx = f.left + draw_w - 14.0;
  const double ny = f.top + 6.0;
  svg += fmt::format(R"(<g id="north"><polygon points="{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}" fill="#222"/><text x="{:.1f}" y="{:.1f}" font-size="13" text-anchor="middle">N</text></g>)",
                     nx, ny, nx - 7.0, ny + 20.0, nx + 7.0, ny + 20.0, nx, ny + 34.0);
  svg += "\n";

  // Legend.
  double lx = options.margin_px * 1.5 + draw_w;
  double ly = f.top + 10.0;
  svg += R"(<g id="legend" font-size="13" fill="#222">)";
  svg += "\n";
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-weight="bold">scene context</text>)", lx, ly);
  ly += 20.0;
  std::vector<std::string> contexts{rules.default_context};
  for (const ContextRule& r : rules.contexts) contexts.push_back(r.name);
  for (const std::string& c : contexts) {
    svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="5" stroke-linecap="round"/>)",
                       lx, ly - 4.0, lx + 26.0, ly - 4.0, context_colour(rules, c));
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}">{}</text>)", lx + 36.0, ly, xml_escape(c));
    svg += "\n";
    ly += 20.0;
  }
  ly += 10.0;
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-weight="bold">map</text>)", lx, ly);
  ly += 20.0;
  svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#2e86de" stroke-opacity="0.35" stroke-width="12" stroke-linecap="round"/><text x="{:.1f}" y="{:.1f}">route</text>)",
                     lx + 4.0, ly - 4.0, lx + 22.0, ly - 4.0, lx + 36.0, ly);
  ly += 20.0;
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="26" height="12" fill="#e9e9e9" stroke="#c4c4c4"/><text x="{:.1f}" y="{:.1f}">lanelet</text>)",
                     lx, ly - 10.0, lx + 36.0, ly);
  ly += 20.0;
  svg += fmt::format(R"svg(<rect x="{:.1f}" y="{:.1f}" width="26" height="12" fill="url(#zebra)" stroke="#b7950b"/><text x="{:.1f}" y="{:.1f}">crosswalk</text>)svg",
                     lx, ly - 10.0, lx + 36.0, ly);
  ly += 20.0;
  svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#111" stroke-width="3"/><text x="{:.1f}" y="{:.1f}">stop line</text>)",
                     lx, ly - 4.0, lx + 26.0, ly - 4.0, lx + 36.0, ly);
  ly += 20.0;
  svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#2c3e50" stroke-width="5" stroke-linecap="round"/><text x="{:.1f}" y="{:.1f}">traffic light</text>)",
                     lx + 4.0, ly - 4.0, lx + 22.0, ly - 4.0, lx + 36.0, ly);
  ly += 30.0;
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-weight="bold">route events</text>)", lx, ly);
  ly += 22.0;
  for (const EventKind kind : kAllEventKinds) {
    if (kind == EventKind::end_of_route) continue;
    const Marker m = marker_of(kind);
    draw_marker(svg, lx + 13.0, ly - 4.0, m);
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}">{}</text>)", lx + 36.0, ly, m.label);
    svg += "\n";
    ly += 22.0;
  }
  svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="6" fill="#27ae60"/><text x="{:.1f}" y="{:.1f}">start of drive</text>)",
                     lx + 13.0, ly - 4.0, lx + 36.0, ly);
  ly += 22.0;
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="11" height="11" fill="#000"/><text x="{:.1f}" y="{:.1f}">end of drive</text>)",
                     lx + 7.5, ly - 9.5, lx + 36.0, ly);
  svg += "\n</g>\n</svg>\n";
  return svg;
}

}  // namespace navee::nav
