#pragma once
// The pieces navee's self-contained HTML reports (`navee report`, `navee drive`'s report.html) build their
// pages from: escaped table cells and one style sheet, so that the reports look alike and a fix to either
// reaches both.

#include <navee/core/svg_chart.hpp>

#include <string>
#include <string_view>

namespace navee::html {

// Text for an element or a quoted attribute; HTML needs nothing beyond xml_escape.
inline std::string esc(std::string_view text) { return xml_escape(text); }

// Table cells holding escaped text; td_num right-aligns figures (the style's td.num).
std::string td(std::string_view text);
std::string td_num(std::string_view text);
std::string th(std::string_view text);

// A row of a key/value table (table.kv): the key escaped, the value already HTML.
std::string kv_row(std::string_view key, std::string_view value_html);

// The reports' style sheet, for a <style> element: page (max_width_px wide), headings, code, tables,
// figures and .muted, with table_rules (a report's own table and row rules, one a line, each ending in
// '\n') after the shared table rules.
std::string report_style(int max_width_px, std::string_view table_rules);

}  // namespace navee::html
