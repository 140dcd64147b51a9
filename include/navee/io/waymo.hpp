#pragma once
// Waymo Open Dataset perception (v1) frames: a TFRecord record's data decoded as a
// `waymo.open_dataset.Frame` (third_party/waymo_open_dataset, decoded with protobuf-lite behind this
// header), keeping what navee imports: the segment's context, the camera images (JPEG bytes as stored)
// and the 2D camera labels. Plain navee types: no protobuf type reaches this header.

#include <navee/io/manifest.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navee::waymo {

// CameraName.Name: UNKNOWN 0, FRONT 1, FRONT_LEFT 2, FRONT_RIGHT 3, SIDE_LEFT 4, SIDE_RIGHT 5, and the
// rear cameras of later releases (REAR_LEFT 6, REAR 7, REAR_RIGHT 8).
std::string camera_name(int camera);                          // "FRONT"; "CAMERA_9" for an unknown value
std::optional<int> camera_from_name(std::string_view name);  // "FRONT", "front_left", ...

// Label.Type of a camera label.
enum class ObjectType : int { Unknown = 0, Vehicle = 1, Pedestrian = 2, Sign = 3, Cyclist = 4 };
std::string_view object_type_name(ObjectType type);                 // vehicle, pedestrian, sign, cyclist, unknown
std::optional<ObjectType> object_type_from_name(std::string_view name);  // the same names (or TYPE_VEHICLE ...)

// A camera label: an axis-aligned box in image pixels, `length` along x and `width` along y.
struct CameraBox {
  std::string id;
  ObjectType type = ObjectType::Unknown;
  int type_id = 0;  // the raw Label.Type (type is Unknown for values outside 1..4)
  double center_x = 0, center_y = 0, length = 0, width = 0;
  // Top-left [x, y, w, h]: x = center_x - length/2, y = center_y - width/2, w = length, h = width.
  BoundingBox top_left() const { return {center_x - length / 2, center_y - width / 2, length, width}; }
};

struct CameraImage {
  int camera = 0;
  std::string jpeg;  // the record's bytes, unchanged
};

struct CameraLabels {
  int camera = 0;
  std::vector<CameraBox> boxes;
};

struct CameraCalibration {
  int camera = 0;
  int width = 0, height = 0;  // 0 when absent
};

struct Frame {
  std::string context_name;  // the segment
  int64_t timestamp_micros = 0;
  std::string time_of_day, weather, location;  // context.stats ("Day", "sunny", "location_sf")
  std::vector<CameraCalibration> calibrations;
  std::vector<CameraImage> images;          // in record order
  std::vector<CameraLabels> camera_labels;  // a camera listed here was labelled, even with no boxes

  const CameraImage* image(int camera) const;
  const CameraLabels* labels(int camera) const;  // nullptr: that camera was not labelled in this frame
  const CameraCalibration* calibration(int camera) const;
};

// Decodes one serialized Frame. Throws navee::Error starting with `where` when the bytes are not a
// Frame message (protobuf refuses them) or when the frame has neither a context name nor a camera image.
Frame decode_frame(std::string_view bytes, std::string_view where);

}  // namespace navee::waymo
