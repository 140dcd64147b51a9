#pragma once
// Cyclone return codes into navee errors that say what was being done.

#include <navee/core/error.hpp>

#include <dds/dds.h>

#include <string_view>

namespace navee::dds {

// Cyclone returns a negative code on failure, a handle or a count on success.
inline int32_t dds_check(int32_t rc, std::string_view what) {
  if (rc < 0) fail("DDS: {} failed: {} ({})", what, dds_strretcode(rc), rc);
  return rc;
}

}  // namespace navee::dds
