#pragma once
// Self-contained SVG line charts (no scripts, no external fonts): latency against exit layer, layer-wise
// accuracy per task. Inline them in HTML reports or write them as .svg files.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  bool dashed = false;  // e.g. the full-depth reference line
  bool markers = true;
  std::string color;    // empty: taken from the palette
};

// A vertical line across the plot at x (e.g. the selected exit layer), labelled at the top. Markers that
// share the plot stack their labels downwards so that neighbours do not overprint each other.
struct ChartMarker {
  double x = 0;
  std::string label;
  std::string color = "#444444";
  bool dashed = true;
};

struct ChartSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width = 720;
  int height = 420;
  std::optional<double> y_min, y_max;  // default: fitted to the data (with zero included for y >= 0 data)
  bool integer_x = false;              // ticks on whole numbers (layers)
  std::string y_unit;                  // appended to y tick labels, e.g. "%"
  std::vector<ChartMarker> x_markers;  // drawn over the series; outside the x range: left out
};

std::string svg_line_chart(const ChartSpec& spec, const std::vector<ChartSeries>& series);

// A "nice" axis tick step, 1, 2 or 5 times a power of ten, giving about `target` ticks over the span
// (1 for an empty span): for charts drawn outside svg_line_chart whose axes should read like its axes.
double nice_tick_step(double span, int target);

// Escapes &, <, >, " for SVG/HTML text.
std::string xml_escape(std::string_view s);

}  // namespace navee
