#pragma once
// The line walk of navee's small hand-written CSV inputs (a drive's trajectory, its camera frames): what
// counts as a line, a comment or a field is decided here once, so that the files a user writes for one
// read the same in the other, and each parser only says what its columns mean. No quoting: none of these
// files has a comma inside a field.

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

// One line that holds data (or the header): its 1-based number in the file, counting blank and comment
// lines too, so that an error points at the line an editor shows; the trimmed text, for messages that
// quote it; and its fields, each trimmed.
struct CsvLine {
  size_t number = 0;
  std::string_view text;
  std::span<const std::string_view> fields;
};

// Calls on_line for each line of text that is neither blank nor a '#' comment, in order. A leading UTF-8
// byte-order mark (spreadsheet exports) is skipped; "\r\n" line ends read as "\n". The views in a CsvLine
// point into text and last only for the call.
void for_each_csv_line(std::string_view text, const std::function<void(const CsvLine&)>& on_line);

// s without leading and trailing spaces and tabs, nor a trailing '\r'.
std::string_view csv_trim(std::string_view s);

// The trimmed pieces of s between separators: "a, b," gives {"a", "b", ""}.
std::vector<std::string_view> csv_split(std::string_view s, char sep);

// The header's column names in lower case: headers compare case-insensitively ("T,X" is "t,x").
std::vector<std::string> csv_header_names(std::span<const std::string_view> fields);

// Parses the whole field as a finite number; false (value unspecified) for "", "1x", "nan" or "inf".
bool csv_finite_number(std::string_view field, double& value);

}  // namespace navee
