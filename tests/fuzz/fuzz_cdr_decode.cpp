// libFuzzer target: any bytes as every ROS message type navee decodes, for the pinned autoware_msgs release
// and for one before both version switches (1.4.0: no MapProjectorInfo.scale_factor, no traffic-light
// predictions). A decode may fail with navee::Error and nothing else; a message that decodes must re-encode to
// bytes that decode again and re-encode identically (the codec round trip is stable).

#include <navee/core/error.hpp>
#include <navee/ros/codec.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <tuple>

namespace {

template <class T>
void decode_as(std::span<const uint8_t> bytes, const navee::ros::MessageOptions& options) {
  T message;
  try {
    message = navee::ros::decode<T>(bytes, "<fuzz>", options);
  } catch (const navee::Error&) {
    return;
  }
  // From here on nothing may throw: what navee wrote, navee must read.
  const std::vector<uint8_t> once = navee::ros::encode(message, options);
  const T again = navee::ros::decode<T>(once, "<fuzz: re-encoded>", options);
  if (navee::ros::encode(again, options) != once) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  for (const navee::ros::MessageOptions& options :
       {navee::ros::MessageOptions{}, navee::ros::MessageOptions{navee::ros::AutowareMsgsVersion{1, 4, 0}}}) {
    std::apply([&](auto... types) { (decode_as<decltype(types)>(bytes, options), ...); }, navee::ros::MessageTypes{});
  }
  return 0;
}
