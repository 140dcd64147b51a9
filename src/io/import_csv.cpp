// A plain CSV -> manifest records. The first non-blank line is the header naming the columns, in any
// order: image, task, label (required), x, y, w, h (all four or none), split, id. Fields may be quoted
// ("a, b" and "" for a quote inside); a record is one line. Blank lines and lines starting with '#' are
// skipped. A record without an id gets its line number as id ("<line>").

#include "io/manifest_support.hpp"

#include <navee/core/csv_lines.hpp>
#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include <charconv>
#include <fstream>
#include <map>
#include <sstream>

namespace navee {
namespace {

// Splits one CSV line; false when a quoted field is not closed (or has text after its closing quote).
bool split_fields(std::string_view line, std::vector<std::string>& fields) {
  fields.clear();
  size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field += line[i++];
      }
      if (!closed) return false;
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i < line.size() && line[i] != ',') return false;
    } else {
      const size_t end = std::min(line.find(',', i), line.size());
      field = std::string(csv_trim(line.substr(i, end - i)));
      i = end;
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

std::optional<double> parse_number(std::string_view s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

constexpr std::string_view kColumns[] = {"image", "task", "label", "x", "y", "w", "h", "split", "id"};

}  // namespace

Manifest import_csv(const std::filesystem::path& csv_path, const ImportOptions& options) {
  validate_split_fractions(options.split_fractions);
  std::ifstream in(csv_path, std::ios::binary);
  if (!in) fail("{}: cannot open the CSV file", csv_path.string());
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string_view text = buffer.view();
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);

  Manifest manifest;
  manifest.path = csv_path;
  io_detail::ProblemLog log(manifest, options.strict);
  io_detail::RecordChecks checks(options.check_images, nullptr);
  const std::filesystem::path root_dir = options.image_root.empty() ? csv_path.parent_path() : options.image_root;

  std::map<std::string, size_t, std::less<>> column;  // name -> index
  size_t n_columns = 0;
  std::vector<std::string> fields;
  int line_number = 0;
  while (!text.empty()) {
    const size_t end = text.find('\n');
    const std::string_view line = csv_trim(text.substr(0, end));
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++line_number;
    ++manifest.lines_read;
    if (line.empty() || line.front() == '#') continue;

    if (n_columns == 0) {  // the header
      if (!split_fields(line, fields)) fail("{}:{}: header: unterminated quote", csv_path.string(), line_number);
      for (size_t i = 0; i < fields.size(); ++i) {
        bool known = false;
        for (const std::string_view c : kColumns) known = known || fields[i] == c;
        if (!known) {
          fail("{}:{}: header: unknown column '{}' (expected image, task, label[, x, y, w, h][, split][, id])",
               csv_path.string(), line_number, fields[i]);
        }
        if (!column.emplace(fields[i], i).second) fail("{}:{}: header: column '{}' twice", csv_path.string(), line_number, fields[i]);
      }
      for (const char* required : {"image", "task", "label"}) {
        if (column.count(required) == 0) fail("{}:{}: header: missing column '{}'", csv_path.string(), line_number, required);
      }
      const size_t box_columns = column.count("x") + column.count("y") + column.count("w") + column.count("h");
      if (box_columns != 0 && box_columns != 4) fail("{}:{}: header: a box needs all of x, y, w, h", csv_path.string(), line_number);
      n_columns = fields.size();
      continue;
    }

    if (!split_fields(line, fields)) {
      log.add(csv_path, line_number, {}, "unterminated quoted field");
      continue;
    }
    if (fields.size() != n_columns) {
      log.add(csv_path, line_number, {}, fmt::format("{} fields, the header has {}", fields.size(), n_columns));
      continue;
    }
    const auto field = [&](std::string_view name) -> const std::string* {
      const auto it = column.find(name);
      return it == column.end() ? nullptr : &fields[it->second];
    };
    std::vector<std::string> why;
    ManifestRecord r;
    r.line = line_number;
    r.id = field("id") != nullptr && !field("id")->empty() ? *field("id") : std::to_string(line_number);
    for (const char* required : {"image", "task", "label"}) {
      if (field(required)->empty()) why.push_back(fmt::format("empty {}", required));
    }
    if (!field("image")->empty()) r.image = io_detail::resolve_image(root_dir, *field("image"));
    r.task = *field("task");
    r.label = *field("label");
    if (column.count("x") != 0) {
      const std::string* parts[] = {field("x"), field("y"), field("w"), field("h")};
      size_t empty = 0;
      for (const auto* p : parts) empty += p->empty() ? 1 : 0;
      if (empty == 4) {
        // no box on this row: the whole frame
      } else if (empty != 0) {
        why.push_back("a box needs all of x, y, w, h (some are empty)");
      } else {
        double v[4] = {};
        bool ok = true;
        for (size_t i = 0; i < 4; ++i) {
          const auto n = parse_number(*parts[i]);
          if (!n) {
            why.push_back(fmt::format("box {} '{}' is not a number", kColumns[3 + i], *parts[i]));
            ok = false;
          } else {
            v[i] = *n;
          }
        }
        if (ok) r.box = BoundingBox{v[0], v[1], v[2], v[3]};
      }
    }
    if (const std::string* s = field("split"); s != nullptr && !s->empty()) {
      if (const auto split = split_from_name(*s)) {
        r.split = *split;
        r.split_given = true;
      } else {
        why.push_back(fmt::format("unknown split '{}' (expected train, calibration or test)", *s));
      }
    }
    for (std::string& reason : checks.problems(r)) why.push_back(std::move(reason));
    if (!why.empty()) {
      std::string message;
      for (const auto& reason : why) message += (message.empty() ? "" : "; ") + reason;
      log.add(csv_path, line_number, "id " + r.id, std::move(message));
      continue;
    }
    if (!r.split_given) r.split = split_for_id(r.id, options.split_fractions, options.split_seed);
    checks.keep(r);
    manifest.records.push_back(std::move(r));
  }
  if (n_columns == 0) fail("{}: empty CSV (expected a header: image,task,label[,x,y,w,h][,split][,id])", csv_path.string());
  return manifest;
}

}  // namespace navee
