// Self-contained SVG line charts: markers for exit layers, units on the y axis, escaping.

#include <navee/core/svg_chart.hpp>

#include <gtest/gtest.h>

#include <string>

namespace navee {
namespace {

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

ChartSpec layer_spec() {
  ChartSpec spec;
  spec.title = "accuracy";
  spec.integer_x = true;
  spec.y_min = 0;
  spec.y_max = 100;
  return spec;
}

const std::vector<ChartSeries> kSeries = {{"train", {1, 2, 3, 4}, {10, 40, 70, 80}, false, true, ""},
                                          {"full", {1, 4}, {80, 80}, true, false, ""}};

TEST(SvgChart, DrawsSeriesDashedReferenceAndEscapes) {
  ChartSpec spec = layer_spec();
  spec.title = "a <b> & c";
  const std::string svg = svg_line_chart(spec, kSeries);
  EXPECT_EQ(count(svg, "<polyline"), 2u);
  EXPECT_EQ(count(svg, "stroke-dasharray=\"6 4\""), 2u);  // the dashed series and its legend swatch
  EXPECT_EQ(count(svg, "<circle"), 4u);                   // markers only on the first series
  EXPECT_NE(svg.find("a &lt;b&gt; &amp; c"), std::string::npos);
  EXPECT_EQ(svg.find("<b>"), std::string::npos);
}

TEST(SvgChart, UnitFollowsEveryYTick) {
  ChartSpec spec = layer_spec();
  spec.y_unit = std::string(1, '%');  // the literal trips GCC 12 -Wrestrict
  const std::string svg = svg_line_chart(spec, kSeries);
  for (const char* tick : {">0%<", ">20%<", ">40%<", ">60%<", ">80%<", ">100%<"}) EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  EXPECT_EQ(svg_line_chart(layer_spec(), kSeries).find("%<"), std::string::npos);
}

TEST(SvgChart, FittedRangeEndsOnATick) {
  ChartSpec spec;
  const std::string svg = svg_line_chart(spec, {{"total", {1, 2, 3}, {62, 98, 146}, false, true, ""}});
  EXPECT_NE(svg.find(">0<"), std::string::npos);    // magnitudes start at zero
  EXPECT_NE(svg.find(">160<"), std::string::npos);  // 146 rounded up to the next tick of step 20
  EXPECT_EQ(svg.find(">180<"), std::string::npos);
}

TEST(SvgChart, MarkersInRangeAreDrawnWithLabelsOthersLeftOut) {
  ChartSpec spec = layer_spec();
  spec.x_markers = {{2, "exit <2>", "#111111", false}, {4, "fraction: 4", "#e07b00", true}, {9, "outside", "#000", true}};
  const std::string svg = svg_line_chart(spec, kSeries);
  EXPECT_NE(svg.find("exit &lt;2&gt;"), std::string::npos);
  EXPECT_NE(svg.find("fraction: 4"), std::string::npos);
  EXPECT_EQ(svg.find("outside"), std::string::npos);
  EXPECT_EQ(count(svg, "stroke-dasharray=\"3 3\""), 1u);  // only the dashed marker in range
  // The marker at the right edge puts its label on its left, so that it stays inside the plot.
  EXPECT_NE(svg.find("text-anchor=\"end\" fill=\"#e07b00\""), std::string::npos);
  EXPECT_NE(svg.find("text-anchor=\"start\" fill=\"#111111\""), std::string::npos);
  // A second label sits one line lower than the first.
  const auto y_of = [&](const std::string& label) {
    const size_t at = svg.rfind("y=\"", svg.find(label));
    return std::stod(svg.substr(at + 3));
  };
  EXPECT_GT(y_of("fraction: 4"), y_of("exit &lt;2&gt;"));
}

}  // namespace
}  // namespace navee
