// libFuzzer target: the MCAP reader (navee::ros::BagReader::open_mcap) on arbitrary bytes, reading every
// message. A navee::Error is the only acceptable failure; any crash, sanitizer report, hang or other
// exception is a bug. Seeds: tests/ros/data/*.mcap and tests/fuzz/corpus/fuzz_bag_mcap/ (scripts/run-fuzzers).

#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    auto reader = navee::ros::BagReader::open_mcap(std::span<const uint8_t>(data, size), "fuzz.mcap");
    size_t touched = 0;
    for (const auto& t : reader->topics()) touched += t.name.size() + t.message_definition.size();
    navee::ros::BagMessage m;
    int64_t last = INT64_MIN;
    while (reader->next(m)) {
      if (m.log_time_ns < last) std::abort();  // the reader promises log-time order
      last = m.log_time_ns;
      if (m.topic == nullptr) std::abort();
      for (const uint8_t b : m.data) touched += b;
    }
    for (const auto& w : reader->warnings()) touched += w.size();
    (void)touched;
  } catch (const navee::Error&) {
  }
  return 0;
}
