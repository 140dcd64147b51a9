#include <navee/core/html.hpp>

#include <fmt/format.h>

namespace navee::html {

std::string td(std::string_view text) { return "<td>" + esc(text) + "</td>"; }
std::string td_num(std::string_view text) { return "<td class=\"num\">" + esc(text) + "</td>"; }
std::string th(std::string_view text) { return "<th>" + esc(text) + "</th>"; }

std::string kv_row(std::string_view key, std::string_view value_html) {
  return fmt::format("<tr>{}<td>{}</td></tr>\n", th(key), value_html);
}

std::string report_style(int max_width_px, std::string_view table_rules) {
  std::string css = fmt::format(
      "\nbody {{ font-family: sans-serif; margin: 24px auto; max-width: {}px; color: #222; line-height: 1.4; }}\n",
      max_width_px);
  css += R"(h1 { margin-bottom: 4px; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: 4px; margin-top: 36px; }
code { background: #f3f3f3; padding: 1px 4px; border-radius: 3px; word-break: break-all; }
table { border-collapse: collapse; margin: 12px 0; }
th, td { border: 1px solid #ccc; padding: 4px 10px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
)";
  css += table_rules;
  css += R"(figure { margin: 16px 0; }
figcaption { color: #555; font-size: 13px; }
svg { max-width: 100%; height: auto; }
.muted { color: #666; }
)";
  return css;
}

}  // namespace navee::html
