// Waymo Frame decoding: the protobuf-lite classes generated at build time from
// third_party/waymo_open_dataset (navee_waymo_proto) into the plain types of include/navee/io/waymo.hpp.
// This is the only file that sees the generated code.

#include <navee/io/waymo.hpp>

#include <navee/core/error.hpp>

#include <waymo_open_dataset/dataset.pb.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <climits>

namespace navee::waymo {
namespace {

namespace pb = ::waymo::open_dataset;

constexpr std::array<std::string_view, 9> kCameraNames = {"UNKNOWN",   "FRONT",      "FRONT_LEFT", "FRONT_RIGHT", "SIDE_LEFT",
                                                          "SIDE_RIGHT", "REAR_LEFT", "REAR",       "REAR_RIGHT"};

std::string uppercase(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

std::string camera_name(int camera) {
  if (camera >= 0 && static_cast<size_t>(camera) < kCameraNames.size()) return std::string(kCameraNames[static_cast<size_t>(camera)]);
  return fmt::format("CAMERA_{}", camera);
}

std::optional<int> camera_from_name(std::string_view name) {
  const std::string upper = uppercase(name);
  for (size_t i = 1; i < kCameraNames.size(); ++i) {
    if (kCameraNames[i] == upper) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::string_view object_type_name(ObjectType type) {
  switch (type) {
    case ObjectType::Vehicle: return "vehicle";
    case ObjectType::Pedestrian: return "pedestrian";
    case ObjectType::Sign: return "sign";
    case ObjectType::Cyclist: return "cyclist";
    case ObjectType::Unknown: break;
  }
  return "unknown";
}

std::optional<ObjectType> object_type_from_name(std::string_view name) {
  std::string upper = uppercase(name);
  if (upper.rfind("TYPE_", 0) == 0) upper.erase(0, 5);
  for (const ObjectType t : {ObjectType::Vehicle, ObjectType::Pedestrian, ObjectType::Sign, ObjectType::Cyclist}) {
    if (uppercase(object_type_name(t)) == upper) return t;
  }
  return std::nullopt;
}

const CameraImage* Frame::image(int camera) const {
  const auto it = std::find_if(images.begin(), images.end(), [camera](const CameraImage& i) { return i.camera == camera; });
  return it == images.end() ? nullptr : &*it;
}

const CameraLabels* Frame::labels(int camera) const {
  const auto it =
      std::find_if(camera_labels.begin(), camera_labels.end(), [camera](const CameraLabels& l) { return l.camera == camera; });
  return it == camera_labels.end() ? nullptr : &*it;
}

const CameraCalibration* Frame::calibration(int camera) const {
  const auto it =
      std::find_if(calibrations.begin(), calibrations.end(), [camera](const CameraCalibration& c) { return c.camera == camera; });
  return it == calibrations.end() ? nullptr : &*it;
}

Frame decode_frame(std::string_view bytes, std::string_view where) {
  if (bytes.size() > static_cast<size_t>(INT_MAX)) {
    fail("{}: a record of {} bytes is larger than a protobuf message can be (2 GiB)", where, bytes.size());
  }
  pb::Frame message;
  if (!message.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    fail("{}: not a waymo.open_dataset.Frame protobuf message ({} bytes that protobuf cannot parse as one)", where, bytes.size());
  }
  Frame frame;
  const pb::Context& context = message.context();
  frame.context_name = context.name();
  frame.timestamp_micros = message.timestamp_micros();
  frame.time_of_day = context.stats().time_of_day();
  frame.weather = context.stats().weather();
  frame.location = context.stats().location();
  for (const pb::CameraCalibration& c : context.camera_calibrations()) {
    frame.calibrations.push_back({c.name(), c.width(), c.height()});
  }
  // The JPEG bytes are moved out of the message, not copied (a Waymo camera image is hundreds of KB).
  for (pb::CameraImage& i : *message.mutable_images()) frame.images.push_back({i.name(), std::move(*i.mutable_image())});
  for (const pb::CameraLabels& l : message.camera_labels()) {
    CameraLabels labels{l.name(), {}};
    labels.boxes.reserve(static_cast<size_t>(l.labels_size()));
    for (const pb::Label& label : l.labels()) {
      CameraBox box;
      box.id = label.id();
      box.type_id = label.type();
      box.type = box.type_id >= 1 && box.type_id <= 4 ? static_cast<ObjectType>(box.type_id) : ObjectType::Unknown;
      box.center_x = label.box().center_x();
      box.center_y = label.box().center_y();
      box.length = label.box().length();
      box.width = label.box().width();
      labels.boxes.push_back(std::move(box));
    }
    frame.camera_labels.push_back(std::move(labels));
  }
  if (frame.context_name.empty() && frame.images.empty()) {
    fail("{}: not a Waymo perception frame: the Frame message has neither a context name nor a camera image", where);
  }
  return frame;
}

}  // namespace navee::waymo
