#pragma once
// What the online runtime takes in per camera frame and hands on: the scene context it ran under, per task
// the exit layer used, the answer label with its probabilities and confidence, any safety fallback with
// its reason, and where the time went. `navee drive` writes one of these per frame as a JSON line
// (frames.jsonl); the Autoware node publishes the same content.

#include <navee/io/manifest.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navee::runtime {

// A region of interest a detector (e.g. Autoware's map-based traffic-light ROI) gives for one task. Tasks
// whose definition crops to a box run once per ROI; without one they run on the whole frame at full
// depth (the exit was profiled on crops), flagged with fallback "no_roi".
struct TaskRoi {
  std::string task;
  BoundingBox box;  // pixels, top-left x, y, width, height (the manifest's convention)
};

// A camera image held in memory (a live or recorded ROS camera message) instead of a file: compressed
// bytes (JPEG/PNG, `raw_encoding` empty) or raw rows in a sensor_msgs/Image encoding.
struct InMemoryImage {
  std::vector<uint8_t> bytes;
  std::string raw_encoding;  // "" compressed; else rgb8, bgr8, rgba8, bgra8, mono8
  uint32_t width = 0, height = 0, step = 0;
  bool big_endian = false;
};

struct CameraFrame {
  double t_s = 0.0;                 // capture time, the clock the poses use
  std::filesystem::path image;      // JPEG or PNG (or, with `memory`, the name errors and frames.jsonl use)
  std::shared_ptr<const InMemoryImage> memory;  // when set, the image is this, not the file
  std::string camera = "front";
  std::vector<TaskRoi> rois;
  int64_t index = 0;                // position in the input stream
};

// Why a task did not run at the exit the table gives it (empty: it did). Stable names: they appear in
// frames.jsonl and the report.
namespace fallback {
inline constexpr const char* kStalePose = "stale_pose";          // pose older than the threshold
inline constexpr const char* kStaleRoute = "stale_route";        // route missing or older than the threshold
inline constexpr const char* kMissingContext = "missing_context";  // context not in the table's contexts map
inline constexpr const char* kMissingTask = "missing_task";      // context names a task the table has no exit for
inline constexpr const char* kNoRoi = "no_roi";                  // box task, frame carried no ROI for it
inline constexpr const char* kLowConfidence = "low_confidence";  // escalated deeper: top probability under tau

// Adds a fallback to what a task already carries: names joined with '+', reasons with "; ".
inline void append(std::string& names, std::string& reasons, std::string_view name, std::string_view reason) {
  if (!names.empty()) names += '+';
  names += name;
  if (!reasons.empty()) reasons += "; ";
  reasons += reason;
}
}  // namespace fallback

struct TaskResult {
  std::string task;
  int planned_exit = 0;   // what the exit table (or the fallback) asked for
  int exit_layer = 0;     // what produced the answer (deeper than planned after confidence escalation)
  std::string label;      // argmax label ("" when scoring could not decide)
  std::map<std::string, double> probs;  // label -> probability at exit_layer
  double confidence = 0;  // top label probability
  std::string fallback;   // "" or a fallback:: name; several are joined with '+'
  std::string fallback_reason;  // human-readable: the numbers behind the fallback
  std::optional<BoundingBox> roi;  // the crop the task looked at (box tasks)
  std::vector<int> escalation_path;  // exits tried, in order (planned first), when escalated
  double ms = 0;          // this task's own work: its question (and escalation), not the shared prefix
  double escalation_ms = 0;  // the extra cost of escalation, part of ms
};

struct StageLatency {
  double decode_ms = 0;      // image file -> pixels
  double preprocess_ms = 0;  // crops, resize, tiles
  double vision_ms = 0;      // CLIP + projector
  double prefill_ms = 0;     // the shared prefix: system text and image rows, once per view
  double tasks_ms = 0;       // every task's question (sum of TaskResult::ms)
  double total_ms = 0;       // wall time of the frame, start to result
};

struct FrameResult {
  double t_s = 0.0;
  int64_t index = 0;
  std::filesystem::path image;
  std::string camera;
  std::string context;                      // the scene context the frame ran under
  std::optional<std::string> next_context;  // announced by the lookahead, with its distance
  std::optional<double> next_distance_m;
  std::optional<double> pose_age_s;         // frame time minus the newest pose's time (nullopt: no pose yet)
  std::optional<double> arc_position_m;     // on the route, when the pose matched it
  std::optional<double> x, y;               // the newest pose, for the map in the report
  std::vector<TaskResult> tasks;
  StageLatency latency;
  int deepest_exit = 0;                     // the deepest block any task of the frame ran
  bool late = false;                        // finished after its deadline (or started past it)
  bool dropped = false;                     // never run: a newer frame replaced it in the queue
  std::string drop_reason;
  double queue_wait_ms = 0;                 // realtime: arrival to start
  bool prefetched_for_next = false;         // pre-switching paged in blocks for the next context here
  // Full-depth reference on the same frame (navee drive's baseline pass), when measured.
  std::optional<double> full_depth_total_ms;
  std::map<std::string, std::string> full_depth_labels;  // task (or task#roi index) -> label at L
  // Ground truth, when the drive's frames come with it (navee drive --truth; generated drives): the same
  // keys as full_depth_labels.
  std::map<std::string, std::string> truth_labels;
};

}  // namespace navee::runtime
