#pragma once
// DDS tests on one machine without multicast (this machine's loopback has no MULTICAST flag): a Cyclone
// configuration with unicast discovery over 127.0.0.1, and a domain id per test so that test processes
// running in parallel never see each other's samples.

#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <string>

namespace navee::test {

inline const char* loopback_cyclone_config() {
  return "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
         "</Discovery></Domain></CycloneDDS>";
}

// Sets CYCLONEDDS_URI to the loopback configuration (for this process and the processes it starts) and
// returns a domain id in 1..230 derived from the running test's name.
inline int use_loopback_domain() {
  setenv("CYCLONEDDS_URI", loopback_cyclone_config(), 1);
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "navee";
  return 1 + int(std::hash<std::string>{}(name) % 230);
}

}  // namespace navee::test
