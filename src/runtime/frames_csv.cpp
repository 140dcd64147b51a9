// The camera stream of `navee drive`: t,image[,camera[,rois]] rows with per-line errors, as strict as the
// trajectory CSV the poses come from (the two share a clock, so a bad time stamp is caught here, not as a
// frame that silently runs under the wrong context).

#include <navee/core/error.hpp>
#include <navee/runtime/drive_io.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace navee::runtime {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t at = line.find(sep, start);
    out.push_back(trim(line.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start)));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool parse_finite(std::string_view f, double& v) {
  const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  return !f.empty() && ec == std::errc() && ptr == f.data() + f.size() && std::isfinite(v);
}

constexpr const char* kColumns[] = {"t", "image", "camera", "rois"};
constexpr const char* kHeaders = "'t,image', 't,image,camera' or 't,image,camera,rois'";

// One ROI entry, TASK=X Y W H. The corner may lie off the image (a detector's box at the frame's edge: the
// crop clamps it); the size may not be empty, a zero-area crop has nothing to answer about.
TaskRoi parse_roi(std::string_view entry, size_t k, const std::string& where) {
  const size_t eq = entry.find('=');
  if (eq == std::string_view::npos) {
    fail("{}: column 'rois': entry {} '{}': expected TASK=X Y W H, got no '='", where, k + 1, entry);
  }
  TaskRoi roi;
  roi.task = std::string(trim(entry.substr(0, eq)));
  if (roi.task.empty()) fail("{}: column 'rois': entry {} '{}': expected a task id before '='", where, k + 1, entry);
  std::vector<std::string_view> numbers;
  std::string_view rest = trim(entry.substr(eq + 1));
  while (!rest.empty()) {
    const size_t gap = rest.find_first_of(" \t");
    numbers.push_back(rest.substr(0, gap));
    rest = gap == std::string_view::npos ? std::string_view() : trim(rest.substr(gap));
  }
  if (numbers.size() != 4) {
    fail("{}: column 'rois': entry {} ({}): expected 4 numbers X Y W H after '=', got {} in '{}'", where, k + 1,
         roi.task, numbers.size(), entry);
  }
  static constexpr const char* kParts[] = {"X", "Y", "W", "H"};
  double v[4] = {};
  for (size_t i = 0; i < 4; ++i) {
    if (!parse_finite(numbers[i], v[i])) {
      fail("{}: column 'rois': entry {} ({}): {}: expected a finite number, got '{}'", where, k + 1, roi.task,
           kParts[i], numbers[i]);
    }
  }
  if (v[2] <= 0.0 || v[3] <= 0.0) {
    fail("{}: column 'rois': entry {} ({}): expected width and height > 0 pixels, got {} x {}", where, k + 1,
         roi.task, v[2], v[3]);
  }
  roi.box = BoundingBox{v[0], v[1], v[2], v[3]};
  return roi;
}

}  // namespace

std::vector<CameraFrame> parse_frames_csv(std::string_view text, const std::string& source_name,
                                          const std::filesystem::path& base_dir) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a byte-order mark from spreadsheet exports
  std::vector<CameraFrame> frames;
  size_t columns = 0;  // 0 until the header has been read
  size_t line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') {
      if (end == text.size()) break;
      continue;
    }
    const std::vector<std::string_view> fields = split(line, ',');
    if (columns == 0) {
      std::vector<std::string> names;
      for (std::string_view f : fields) names.push_back(lower(f));
      const bool known = names.size() >= 2 && names.size() <= 4 &&
                         std::equal(names.begin(), names.end(), std::begin(kColumns));
      if (!known) fail("{}:{}: expected the header row {}, got '{}'", source_name, line_no, kHeaders, line);
      columns = names.size();
      if (end == text.size()) break;
      continue;
    }
    const std::string where = fmt::format("{}:{}", source_name, line_no);
    if (fields.size() != columns) {
      std::string expected = kColumns[0];
      for (size_t c = 1; c < columns; ++c) expected += std::string(",") + kColumns[c];
      fail("{}: expected {} comma-separated values ({}), got {}", where, columns, expected, fields.size());
    }
    CameraFrame frame;
    if (!parse_finite(fields[0], frame.t_s)) fail("{}: column 't': expected a finite number, got '{}'", where, fields[0]);
    if (!frames.empty() && frame.t_s < frames.back().t_s) {
      fail("{}: column 't': t={} is before the previous row's t={} (time must not decrease)", where, frame.t_s,
           frames.back().t_s);
    }
    if (fields[1].empty()) fail("{}: column 'image': expected an image path, got ''", where);
    frame.image = std::filesystem::path(std::string(fields[1]));
    if (frame.image.is_relative() && !base_dir.empty()) frame.image = base_dir / frame.image;
    // An empty camera cell means the default, as a missing column does.
    if (columns >= 3 && !fields[2].empty()) frame.camera = std::string(fields[2]);
    if (columns == 4) {
      const std::vector<std::string_view> entries = split(fields[3], ';');
      for (size_t k = 0; k < entries.size(); ++k) {
        if (entries[k].empty()) continue;  // an empty cell, or a trailing ';'
        frame.rois.push_back(parse_roi(entries[k], k, where));
      }
    }
    frame.index = static_cast<int64_t>(frames.size());
    frames.push_back(std::move(frame));
    if (end == text.size()) break;
  }
  if (columns == 0) fail("{}: empty frames CSV: expected a header row {} and frames", source_name, kHeaders);
  if (frames.empty()) fail("{}: the frames CSV has a header but no frames", source_name);
  return frames;
}

std::vector<CameraFrame> load_frames_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open frames CSV", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_frames_csv(text.str(), file.string(), file.parent_path());
}

}  // namespace navee::runtime
