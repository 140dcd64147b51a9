#include <navee/dds/participant.hpp>

#include "dds_check.hpp"

#include <charconv>
#include <cstdlib>
#include <string>

namespace navee::dds {

int ros_domain_id(std::optional<int> explicit_id) {
  // ROS 2 allows 0..232 with the default port mapping (docs.ros.org "About Domain ID"); a bigger id would
  // put the ports outside the ephemeral-free range and is refused by rmw too.
  auto check = [](long id, std::string_view from) {
    if (id < 0 || id > 232) fail("DDS domain id {} (from {}): expected 0..232 as ROS 2 uses", id, from);
    return int(id);
  };
  if (explicit_id) return check(*explicit_id, "--domain");
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env == nullptr || *env == '\0') return 0;
  long id = 0;
  const std::string_view text(env);
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc{} || end != text.data() + text.size()) fail("ROS_DOMAIN_ID='{}': expected an integer 0..232", text);
  return check(id, "ROS_DOMAIN_ID");
}

Participant::Participant(const ParticipantOptions& options) : domain_id_(ros_domain_id(options.domain_id)) {
  // Cyclone reads $CYCLONEDDS_URI (file URI or inline XML) itself when the domain is created implicitly,
  // exactly as under rmw_cyclonedds, so the Autoware machine's config applies unchanged.
  handle_ = dds_check(dds_create_participant(dds_domainid_t(domain_id_), nullptr, nullptr),
                      "creating a participant on domain " + std::to_string(domain_id_) +
                          " (check CYCLONEDDS_URI and the network interface it names)");
}

Participant::~Participant() {
  if (handle_ > 0) dds_delete(handle_);
}

}  // namespace navee::dds
