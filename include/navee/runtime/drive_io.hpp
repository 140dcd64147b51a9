#pragma once
// `navee drive` files: the camera stream as CSV in, one JSON object per frame out (frames.jsonl).
//
// Frames CSV: a header row naming the columns t,image or t,image,camera or t,image,camera,rois (in that
// order), then one frame per row: t in seconds on the trajectory's clock (non-decreasing), the image path
// relative to the CSV's folder (or absolute), the camera name (default "front"), and optional regions of
// interest for box-cropping tasks: entries separated by ';', each TASK=X Y W H in pixels (top-left, as in
// manifests), e.g. `traffic_light_state=412 88 18 44;pedestrian=100 150 30 80`. Blank lines and lines
// starting with '#' are skipped. Errors name the file, the line and the column.

#include <navee/runtime/frame_result.hpp>

#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::runtime {

// base_dir resolves relative image paths.
std::vector<CameraFrame> parse_frames_csv(std::string_view text, const std::string& source_name,
                                          const std::filesystem::path& base_dir);
std::vector<CameraFrame> load_frames_csv(const std::filesystem::path& file);

// Ground truth for a drive's frames (navee drive --truth; navee-demo-drive writes it): JSON Lines, one
// object per frame with "image" (the path as frames.csv gives it, relative to this file's folder or
// absolute) and "labels" {key: label}, keys as FrameResult::full_depth_labels ("pedestrian" for a task's
// first ROI of the frame, "pedestrian#1" for its second, ...), and optionally "rois" [{task, label}, ...]
// in the CSV's ROI order, which give the per-ROI keys (and override "labels"). Other keys are ignored.
// Returns the labels
// per frame index (CameraFrame::index) of the frames that have a line. Errors name the file and line.
std::map<int64_t, std::map<std::string, std::string>> load_drive_truth(const std::filesystem::path& file,
                                                                      std::span<const CameraFrame> frames);

// One frame as a single-line JSON object (no trailing newline). Keys: t, index, image, camera, context,
// next_context, next_distance_m, pose_age_s, arc_position_m, x, y, tasks [{task, planned_exit,
// exit_layer, label, probs {label: p}, confidence, fallback, fallback_reason, roi [x,y,w,h] | null,
// escalation_path, ms, escalation_ms}], latency_ms {decode, preprocess, vision, prefill, tasks, total},
// deepest_exit, late, dropped, drop_reason, queue_wait_ms, prefetched_for_next, full_depth_total_ms,
// full_depth_labels. Optional values are null when absent.
std::string frame_result_json(const FrameResult& r);
// The inverse, for reports and tests; errors name the source and what is wrong.
FrameResult frame_result_from_json(std::string_view line, const std::string& source_name);
std::vector<FrameResult> load_frames_jsonl(const std::filesystem::path& file);

}  // namespace navee::runtime
