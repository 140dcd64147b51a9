// The camera stream of `navee drive`: t,image[,camera[,rois]] rows with per-line errors, as strict as the
// trajectory CSV the poses come from (the two share a clock, so a bad time stamp is caught here, not as a
// frame that silently runs under the wrong context).

#include <navee/core/csv_lines.hpp>
#include <navee/core/error.hpp>
#include <navee/runtime/drive_io.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace navee::runtime {
namespace {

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
  roi.task = std::string(csv_trim(entry.substr(0, eq)));
  if (roi.task.empty()) fail("{}: column 'rois': entry {} '{}': expected a task id before '='", where, k + 1, entry);
  std::vector<std::string_view> numbers;
  std::string_view rest = csv_trim(entry.substr(eq + 1));
  while (!rest.empty()) {
    const size_t gap = rest.find_first_of(" \t");
    numbers.push_back(rest.substr(0, gap));
    rest = gap == std::string_view::npos ? std::string_view() : csv_trim(rest.substr(gap));
  }
  if (numbers.size() != 4) {
    fail("{}: column 'rois': entry {} ({}): expected 4 numbers X Y W H after '=', got {} in '{}'", where, k + 1,
         roi.task, numbers.size(), entry);
  }
  static constexpr const char* kParts[] = {"X", "Y", "W", "H"};
  double v[4] = {};
  for (size_t i = 0; i < 4; ++i) {
    if (!csv_finite_number(numbers[i], v[i])) {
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
  std::vector<CameraFrame> frames;
  size_t columns = 0;  // 0 until the header has been read
  for_each_csv_line(text, [&](const CsvLine& line) {
    const std::span<const std::string_view> fields = line.fields;
    if (columns == 0) {
      const std::vector<std::string> names = csv_header_names(fields);
      const bool known = names.size() >= 2 && names.size() <= 4 &&
                         std::equal(names.begin(), names.end(), std::begin(kColumns));
      if (!known) fail("{}:{}: expected the header row {}, got '{}'", source_name, line.number, kHeaders, line.text);
      columns = names.size();
      return;
    }
    const std::string where = fmt::format("{}:{}", source_name, line.number);
    if (fields.size() != columns) {
      std::string expected = kColumns[0];
      for (size_t c = 1; c < columns; ++c) expected += std::string(",") + kColumns[c];
      fail("{}: expected {} comma-separated values ({}), got {}", where, columns, expected, fields.size());
    }
    CameraFrame frame;
    if (!csv_finite_number(fields[0], frame.t_s)) fail("{}: column 't': expected a finite number, got '{}'", where, fields[0]);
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
      const std::vector<std::string_view> entries = csv_split(fields[3], ';');
      for (size_t k = 0; k < entries.size(); ++k) {
        if (entries[k].empty()) continue;  // an empty cell, or a trailing ';'
        frame.rois.push_back(parse_roi(entries[k], k, where));
      }
    }
    frame.index = static_cast<int64_t>(frames.size());
    frames.push_back(std::move(frame));
  });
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
