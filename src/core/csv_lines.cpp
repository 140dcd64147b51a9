#include <navee/core/csv_lines.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace navee {

void for_each_csv_line(std::string_view text, const std::function<void(const CsvLine&)>& on_line) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  size_t number = 0;
  // pos may reach text.size() + 1: the text after a final '\n' is one more (empty) line.
  for (size_t pos = 0; pos <= text.size();) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = csv_trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++number;
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = csv_split(line, ',');
    on_line(CsvLine{number, line, fields});
  }
}

std::string_view csv_trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> csv_split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t at = s.find(sep, start);
    out.push_back(csv_trim(s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start)));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return out;
}

std::vector<std::string> csv_header_names(std::span<const std::string_view> fields) {
  std::vector<std::string> names;
  for (std::string_view f : fields) {
    std::string name(f);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    names.push_back(std::move(name));
  }
  return names;
}

bool csv_finite_number(std::string_view field, double& value) {
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  return !field.empty() && ec == std::errc() && ptr == field.data() + field.size() && std::isfinite(value);
}

}  // namespace navee
