#pragma once
// The idlc-generated topic descriptors by DDS type name (the types of idl/).

#include <dds/dds.h>

#include <string_view>

namespace navee::dds {

// nullptr when navee has no IDL for the type.
const dds_topic_descriptor_t* find_descriptor(std::string_view dds_type_name);

}  // namespace navee::dds
