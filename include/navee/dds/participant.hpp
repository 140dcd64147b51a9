#pragma once
// A Cyclone DDS domain participant that ROS 2 nodes (Autoware's) see as a peer: same domain id rule as
// rmw_cyclonedds ($ROS_DOMAIN_ID, default 0), same configuration source ($CYCLONEDDS_URI, a file URI or
// inline XML), so navee joins the network the Autoware machine is configured for. No ROS is needed.

#include <optional>
#include <string>

namespace navee::dds {

struct ParticipantOptions {
  std::optional<int> domain_id;  // nullopt: $ROS_DOMAIN_ID when set, else 0 (as ROS 2 does)
};

// The domain id ROS 2 would use: `explicit_id`, else $ROS_DOMAIN_ID (0..232, checked), else 0.
int ros_domain_id(std::optional<int> explicit_id);

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const { return domain_id_; }
  int handle() const { return handle_; }  // the dds_entity_t

 private:
  int domain_id_ = 0;
  int handle_ = 0;
};

}  // namespace navee::dds
