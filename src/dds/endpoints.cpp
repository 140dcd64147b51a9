#include <navee/dds/endpoints.hpp>

#include "dds_check.hpp"
#include "type_registry.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <cctype>
#include <memory>

namespace navee::dds {
namespace {

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

// The rmw_cyclonedds mapping of the ROS profile (create_readwrite_qos): reliability with an infinite
// blocking time, transient-local plus the matching durability service, no auto-dispose, XCDR1 only.
QosPtr make_qos(Qos qos) {
  QosPtr q(dds_create_qos());
  auto history = [&](int32_t depth) {
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
    return depth;
  };
  switch (qos) {
    case Qos::latched: {
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
      dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      const int32_t depth = history(1);
      dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
      break;
    }
    case Qos::state:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      history(1);
      break;
    case Qos::sensor_data:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      history(5);
      break;
    case Qos::reliable:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      history(10);
      break;
  }
  dds_qset_writer_data_lifecycle(q.get(), false);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q.get(), 1, &xcdr1);
  return q;
}

const dds_topic_descriptor_t& descriptor(std::string_view dds_type_name) {
  const dds_topic_descriptor_t* d = find_descriptor(dds_type_name);
  if (d == nullptr) fail("DDS type '{}': navee has no IDL for it (idl/*.idl)", dds_type_name);
  return *d;
}

int create_topic(Participant& participant, const std::string& ros_topic, const std::string& dds_type_name) {
  return dds_check(dds_create_topic(participant.handle(), &descriptor(dds_type_name), dds_topic_name(ros_topic).c_str(),
                                    nullptr, nullptr),
                   "creating topic " + ros_topic + " (" + dds_type_name + ")");
}

int matched_count(int entity, bool publications) {
  dds_return_t n = publications ? dds_get_matched_publications(entity, nullptr, 0)
                                : dds_get_matched_subscriptions(entity, nullptr, 0);
  return n < 0 ? 0 : int(n);
}

}  // namespace

const char* qos_name(Qos qos) {
  switch (qos) {
    case Qos::latched: return "reliable, transient-local, keep last 1";
    case Qos::state: return "reliable, volatile, keep last 1";
    case Qos::sensor_data: return "best effort, volatile, keep last 5";
    case Qos::reliable: return "reliable, volatile, keep last 10";
  }
  return "?";
}

std::string dds_topic_name(std::string_view ros_topic) {
  // ROS 2 name rules (design article "Topic and Service name mapping to DDS"), for a fully qualified name.
  auto bad = [&](std::string_view why) -> std::string {
    fail("ROS topic '{}': {} (expected an absolute name like /sensing/camera/traffic_light/image_raw)", ros_topic, why);
  };
  if (ros_topic.empty() || ros_topic.front() != '/') bad("must start with '/'");
  if (ros_topic.size() > 1 && ros_topic.back() == '/') bad("must not end with '/'");
  size_t token_start = 1;
  for (size_t i = 1; i <= ros_topic.size(); ++i) {
    if (i == ros_topic.size() || ros_topic[i] == '/') {
      if (i == token_start) bad("has an empty token ('//')");
      if (std::isdigit(static_cast<unsigned char>(ros_topic[token_start]))) bad("has a token that starts with a digit");
      token_start = i + 1;
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(ros_topic[i]);
    if (!std::isalnum(c) && c != '_') bad(fmt::format("has the character '{}' (only letters, digits, '_' and '/')", char(c)));
  }
  return "rt" + std::string(ros_topic);
}

Reader::Reader(Participant& participant, std::string ros_topic, std::string dds_type_name, Qos qos)
    : ros_topic_(std::move(ros_topic)), dds_type_name_(std::move(dds_type_name)) {
  topic_ = create_topic(participant, ros_topic_, dds_type_name_);
  QosPtr q = make_qos(qos);
  handle_ = dds_check(dds_create_reader(participant.handle(), topic_, q.get(), nullptr), "creating a reader of " + ros_topic_);
}

Reader::~Reader() {
  if (handle_ > 0) dds_delete(handle_);
  if (topic_ > 0) dds_delete(topic_);
}

std::vector<RawSample> Reader::take() {
  std::vector<RawSample> out;
  constexpr uint32_t kBatch = 16;
  ddsi_serdata* data[kBatch];
  dds_sample_info_t info[kBatch];
  for (;;) {
    const dds_return_t n = dds_check(dds_takecdr(handle_, data, kBatch, info, DDS_ANY_STATE), "taking samples of " + ros_topic_);
    for (dds_return_t i = 0; i < n; ++i) {
      if (info[i].valid_data) {
        RawSample s;
        // The default serdata's serialized form starts with the 4-byte encapsulation header, as rmw's does.
        s.cdr.resize(ddsi_serdata_size(data[i]));
        ddsi_serdata_to_ser(data[i], 0, s.cdr.size(), s.cdr.data());
        s.source_time_ns = info[i].source_timestamp;
        out.push_back(std::move(s));
      }
      ddsi_serdata_unref(data[i]);
    }
    if (uint32_t(n) < kBatch) break;
  }
  return out;
}

int Reader::publisher_count() const { return matched_count(handle_, true); }

Writer::Writer(Participant& participant, std::string ros_topic, std::string dds_type_name, Qos qos)
    : ros_topic_(std::move(ros_topic)), dds_type_name_(std::move(dds_type_name)) {
  topic_ = create_topic(participant, ros_topic_, dds_type_name_);
  QosPtr q = make_qos(qos);
  handle_ = dds_check(dds_create_writer(participant.handle(), topic_, q.get(), nullptr), "creating a writer of " + ros_topic_);
}

Writer::~Writer() {
  if (handle_ > 0) dds_delete(handle_);
  if (topic_ > 0) dds_delete(topic_);
}

void Writer::write_sample(std::string_view type, const void* sample) {
  if (type != dds_type_name_)
    fail("DDS writer of {} ({}): given a {} message", ros_topic_, dds_type_name_, type);
  dds_check(dds_write(handle_, sample), "writing to " + ros_topic_);
}

int Writer::subscriber_count() const { return matched_count(handle_, false); }

WaitSet::WaitSet(Participant& participant) {
  waitset_ = dds_check(dds_create_waitset(participant.handle()), "creating a waitset");
  guard_ = dds_check(dds_create_guardcondition(participant.handle()), "creating a guard condition");
  dds_check(dds_waitset_attach(waitset_, guard_, guard_), "attaching the guard condition");
}

WaitSet::~WaitSet() {
  for (int c : conditions_) dds_delete(c);
  if (guard_ > 0) dds_delete(guard_);
  if (waitset_ > 0) dds_delete(waitset_);
}

void WaitSet::attach(const Reader& reader) {
  const int c = dds_check(dds_create_readcondition(reader.handle(), DDS_ANY_STATE), "creating a read condition of " + reader.ros_topic());
  conditions_.push_back(c);
  dds_check(dds_waitset_attach(waitset_, c, c), "attaching " + reader.ros_topic());
}

bool WaitSet::wait(double timeout_s) {
  const dds_duration_t timeout = timeout_s <= 0 ? 0 : dds_duration_t(timeout_s * 1e9);
  const dds_return_t n = dds_check(dds_waitset_wait(waitset_, nullptr, 0, timeout), "waiting for samples");
  bool woken = false;
  dds_take_guardcondition(guard_, &woken);  // reset, so the next wait blocks again
  return n > 0;
}

void WaitSet::wake() { dds_set_guardcondition(guard_, true); }

}  // namespace navee::dds
