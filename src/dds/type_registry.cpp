#include "type_registry.hpp"

#include <navee/dds/endpoints.hpp>

extern "C" {
#include "autoware_map_msgs.h"
#include "autoware_perception_msgs.h"
#include "autoware_planning_msgs.h"
#include "nav_msgs.h"
#include "navee_msgs.h"
#include "sensor_msgs.h"
#include "tier4_map_msgs.h"
}

#include <array>
#include <utility>

namespace navee::dds {
namespace {

// Every type that travels on a topic navee reads or writes (nested-only types need no descriptor).
constexpr std::array<const dds_topic_descriptor_t*, 9> kDescriptors = {
    &nav_msgs_msg_dds__Odometry__desc,
    &sensor_msgs_msg_dds__Image__desc,
    &sensor_msgs_msg_dds__CompressedImage__desc,
    &autoware_planning_msgs_msg_dds__LaneletRoute__desc,
    &autoware_map_msgs_msg_dds__LaneletMapBin__desc,
    &autoware_map_msgs_msg_dds__MapProjectorInfo__desc,
    &tier4_map_msgs_msg_dds__MapProjectorInfo__desc,
    &autoware_perception_msgs_msg_dds__TrafficLightGroupArray__desc,
    &navee_msgs_msg_dds__NaveeFrameResult__desc,
};

}  // namespace

const dds_topic_descriptor_t* find_descriptor(std::string_view dds_type_name) {
  for (const auto* d : kDescriptors)
    if (dds_type_name == d->m_typename) return d;
  return nullptr;
}

bool has_dds_type(std::string_view dds_type_name) { return find_descriptor(dds_type_name) != nullptr; }

}  // namespace navee::dds
