// rosbag2 bags written by navee's BagWriter and read back through BagReader: both storage formats, all
// three MCAP chunk compressions, topics and counts, bytes, log-time order with interleaved topics and
// out-of-order writes across chunks, topic filters, folders with metadata.yaml and split files.

#include <navee/ros/bag.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <random>
#include <tuple>

#include "support/error_text.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace navee::ros;
using navee::test::error_of;
using navee::test::TempDir;

struct Sent {
  std::string topic;
  int64_t time;
  std::vector<uint8_t> data;
};

std::vector<BagTopic> sample_topics() {
  return {
      {"/sensing/camera/traffic_light/image_raw", "sensor_msgs/msg/Image", "cdr",
       "- history: 1\n  depth: 1\n  reliability: 2\n", "std_msgs/Header header\nuint32 height\n", 0},
      {"/localization/kinematic_state", "nav_msgs/msg/Odometry", "cdr", "", "", 0},
      {"/planning/route", "autoware_planning_msgs/msg/LaneletRoute", "cdr", "", "", 0},
  };
}

// Messages on interleaved topics, with times that go backwards now and then (by more than a chunk).
std::vector<Sent> sample_messages(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  const auto topics = sample_topics();
  std::vector<Sent> out;
  for (size_t i = 0; i < n; ++i) {
    Sent s;
    s.topic = topics[i % 3 == 2 && i % 7 != 0 ? 1 : i % 3].name;
    s.time = 1'700'000'000'000'000'000 + static_cast<int64_t>(i) * 1'000'000;
    if (i % 11 == 5) s.time -= 40'000'000;  // 40 messages back: an earlier chunk's time range
    s.data.resize(4 + rng() % 300);
    s.data[0] = 0;
    s.data[1] = 1;  // CDR_LE encapsulation header
    for (size_t k = 2; k < s.data.size(); ++k) s.data[k] = static_cast<uint8_t>(rng());
    out.push_back(std::move(s));
  }
  return out;
}

void write_bag(const std::filesystem::path& path, BagFormat format, BagCompression compression,
               const std::vector<Sent>& messages, size_t chunk_bytes = 2048) {
  auto w = BagWriter::create(path, format, compression, chunk_bytes);
  for (const auto& t : sample_topics()) w->add_topic(t);
  for (const auto& m : messages) w->write(m.topic, m.time, m.data);
  w->close();
}

// What the reader must give: the messages sorted by time, ties in write order.
std::vector<Sent> expected_order(std::vector<Sent> messages) {
  std::stable_sort(messages.begin(), messages.end(), [](const Sent& a, const Sent& b) { return a.time < b.time; });
  return messages;
}

std::vector<Sent> read_all(BagReader& r) {
  std::vector<Sent> out;
  BagMessage m;
  uint64_t seq = 0;
  while (r.next(m)) {
    EXPECT_EQ(m.sequence, seq++);
    out.push_back({m.topic->name, m.log_time_ns, m.data});
  }
  return out;
}

void expect_same(const std::vector<Sent>& got, const std::vector<Sent>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].topic, want[i].topic) << "message " << i;
    EXPECT_EQ(got[i].time, want[i].time) << "message " << i;
    EXPECT_EQ(got[i].data, want[i].data) << "message " << i;
  }
}

void expect_topics(const BagReader& r, const std::vector<Sent>& messages, bool with_definitions) {
  std::map<std::string, uint64_t> counts;
  for (const auto& m : messages) ++counts[m.topic];
  const auto want = sample_topics();
  ASSERT_EQ(r.topics().size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const auto& t = r.topics()[i];
    EXPECT_EQ(t.name, want[i].name);
    EXPECT_EQ(t.type, want[i].type);
    EXPECT_EQ(t.serialization_format, "cdr");
    EXPECT_EQ(t.offered_qos_profiles, want[i].offered_qos_profiles);
    if (with_definitions) {
      EXPECT_EQ(t.message_definition, want[i].message_definition);
    }
    EXPECT_EQ(t.message_count, counts[t.name]) << t.name;
  }
}

using Case = std::tuple<BagFormat, BagCompression>;

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const auto f = std::get<0>(info.param);
  const auto c = std::get<1>(info.param);
  std::string name = f == BagFormat::mcap ? "mcap" : "sqlite3";
  name += c == BagCompression::zstd ? "_zstd" : c == BagCompression::lz4 ? "_lz4" : "_none";
  return name;
}

class BagRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(BagRoundTrip, WritesAndReadsBackInLogTimeOrder) {
  const auto [format, compression] = GetParam();
  TempDir dir;
  const auto path = dir / (format == BagFormat::mcap ? "drive.mcap" : "drive.db3");
  const auto messages = sample_messages(500, 7);
  write_bag(path, format, compression, messages);
  auto r = BagReader::open(path);
  expect_topics(*r, messages, format == BagFormat::mcap);
  expect_same(read_all(*r), expected_order(messages));
  EXPECT_TRUE(r->warnings().empty()) << r->warnings().front();
  BagMessage m;
  EXPECT_FALSE(r->next(m)) << "the end stays the end";
}

TEST_P(BagRoundTrip, TopicFilterKeepsOnlyTheNamedTopics) {
  const auto [format, compression] = GetParam();
  TempDir dir;
  const auto path = dir / "drive.bag";  // the format comes from the magic bytes, not the name
  const auto messages = sample_messages(200, 3);
  write_bag(path, format, compression, messages);
  auto r = BagReader::open(path);
  r->set_topics({"/planning/route", "/localization/kinematic_state"});
  std::vector<Sent> want;
  for (const auto& m : expected_order(messages))
    if (m.topic != "/sensing/camera/traffic_light/image_raw") want.push_back(m);
  expect_same(read_all(*r), want);

  auto r2 = BagReader::open(path);
  EXPECT_NE(error_of([&] { r2->set_topics({"/nope"}); }).find("no topic '/nope'"), std::string::npos);
}

TEST_P(BagRoundTrip, EmptyBagHasTopicsAndNoMessages) {
  const auto [format, compression] = GetParam();
  TempDir dir;
  const auto path = dir / "empty";
  write_bag(path, format, compression, {});
  auto r = BagReader::open(path);
  EXPECT_EQ(r->topics().size(), 3U);
  BagMessage m;
  EXPECT_FALSE(r->next(m));
}

INSTANTIATE_TEST_SUITE_P(BagFormats, BagRoundTrip,
                         ::testing::Values(Case{BagFormat::sqlite3, BagCompression::none},
                                           Case{BagFormat::mcap, BagCompression::none},
                                           Case{BagFormat::mcap, BagCompression::zstd},
                                           Case{BagFormat::mcap, BagCompression::lz4}),
                         case_name);

TEST(BagMcap, OverlappingChunksMergeInLogTimeOrder) {
  // Small chunks and times that jump back by many chunks: every chunk overlaps several others.
  TempDir dir;
  std::vector<Sent> messages;
  for (int i = 0; i < 300; ++i) {
    const int64_t t = (i % 2 == 0) ? i : 1000 - i;  // two interleaved runs, one rising, one falling
    messages.push_back({i % 3 == 0 ? "/planning/route" : "/localization/kinematic_state", t,
                        std::vector<uint8_t>(20, static_cast<uint8_t>(i))});
  }
  write_bag(dir / "a.mcap", BagFormat::mcap, BagCompression::zstd, messages, 256);
  auto r = BagReader::open(dir / "a.mcap");
  expect_same(read_all(*r), expected_order(messages));
}

TEST(BagMcap, SameTimestampsKeepWriteOrder) {
  TempDir dir;
  std::vector<Sent> messages;
  for (int i = 0; i < 100; ++i)
    messages.push_back({i % 2 == 0 ? "/planning/route" : "/localization/kinematic_state", 42,
                        std::vector<uint8_t>{static_cast<uint8_t>(i)}});
  write_bag(dir / "a.mcap", BagFormat::mcap, BagCompression::lz4, messages, 200);
  write_bag(dir / "a.db3", BagFormat::sqlite3, BagCompression::none, messages);
  for (const auto* name : {"a.mcap", "a.db3"}) {
    auto r = BagReader::open(dir / name);
    expect_same(read_all(*r), messages);
  }
}

TEST(BagWriter, RejectsWhatTheFormatsCannotHold) {
  TempDir dir;
  EXPECT_NE(error_of([&] { BagWriter::create(dir / "a.db3", BagFormat::sqlite3, BagCompression::zstd); })
                .find("uncompressed"),
            std::string::npos);
  auto w = BagWriter::create(dir / "a.mcap", BagFormat::mcap);
  w->add_topic({"/a", "std_msgs/msg/String", "cdr", "", "string data\n", 0});
  EXPECT_NE(error_of([&] { w->add_topic({"/a", "std_msgs/msg/String", "cdr", "", "", 0}); }).find("added twice"),
            std::string::npos);
  const std::vector<uint8_t> d{0, 1, 0, 0};
  EXPECT_NE(error_of([&] { w->write("/b", 1, d); }).find("'/b', which was not added"), std::string::npos);
  EXPECT_NE(error_of([&] { w->write("/a", -1, d); }).find("negative"), std::string::npos);
  w->close();
  EXPECT_NE(error_of([&] { w->write("/a", 1, d); }).find("closed"), std::string::npos);
}

TEST(BagWriter, DestructorCompletesAnUnclosedFile) {
  TempDir dir;
  {
    auto w = BagWriter::create(dir / "a.mcap", BagFormat::mcap, BagCompression::zstd);
    w->add_topic({"/a", "std_msgs/msg/String", "cdr", "", "", 0});
    const std::vector<uint8_t> d{0, 1, 0, 0, 7};
    w->write("/a", 5, d);
  }
  auto r = BagReader::open(dir / "a.mcap");
  EXPECT_TRUE(r->warnings().empty());
  BagMessage m;
  ASSERT_TRUE(r->next(m));
  EXPECT_EQ(m.log_time_ns, 5);
}

TEST(BagDb3, StoresHumbleSchemaAndMetadataYaml) {
  // The tables and the metadata row Humble's sqlite3 plugin writes, checked through a reader of the same
  // file opened as plain bytes: its schema SQL is stored in the file's header pages as text.
  TempDir dir;
  write_bag(dir / "a.db3", BagFormat::sqlite3, BagCompression::none, sample_messages(20, 1));
  std::ifstream in(dir / "a.db3", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* s : {"CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL)",
                        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL",
                        "offered_qos_profiles TEXT NOT NULL", "CREATE INDEX timestamp_idx ON messages (timestamp ASC)",
                        "rosbag2_bagfile_information:", "storage_identifier: sqlite3", "humble"}) {
    EXPECT_NE(bytes.find(s), std::string::npos) << s;
  }
}

// ---- folders ------------------------------------------------------------------------------------------

void write_metadata_yaml(const std::filesystem::path& folder, const std::string& storage,
                         const std::vector<std::string>& files, uint64_t message_count) {
  std::ofstream y(folder / "metadata.yaml");
  y << "rosbag2_bagfile_information:\n"
       "  version: 5\n"
       "  storage_identifier: "
    << storage
    << "\n"
       "  duration:\n    nanoseconds: 1000\n"
       "  starting_time:\n    nanoseconds_since_epoch: 1700000000000000000\n"
       "  message_count: "
    << message_count
    << "\n"
       "  topics_with_message_count:\n"
       "    - topic_metadata:\n        name: /planning/route\n        type: autoware_planning_msgs/msg/LaneletRoute\n"
       "        serialization_format: cdr\n        offered_qos_profiles: \"\"\n      message_count: 0\n"
       "  compression_format: \"\"\n  compression_mode: \"\"\n"
       "  relative_file_paths:\n";
  for (const auto& f : files) y << "    - " << f << "\n";
}

TEST(BagFolder, ReadsSplitFilesAsOneBagInLogTimeOrder) {
  for (const auto format : {BagFormat::mcap, BagFormat::sqlite3}) {
    TempDir dir;
    const auto folder = dir / "rosbag2_2024_01_01-00_00_00";
    std::filesystem::create_directories(folder);
    const std::string ext = format == BagFormat::mcap ? ".mcap" : ".db3";
    const auto all = sample_messages(300, 11);
    // Split as the recorder does (by time), with one message of the second file earlier than the first
    // file's last: the folder merges across files too.
    std::vector<Sent> first(all.begin(), all.begin() + 150), second(all.begin() + 150, all.end());
    second.push_back({"/planning/route", first.back().time - 1, {0, 1, 0, 0, 9}});
    write_bag(folder / ("bag_0" + ext), format, BagCompression::none, first);
    write_bag(folder / ("bag_1" + ext), format, BagCompression::none, second);
    write_metadata_yaml(folder, format == BagFormat::mcap ? "mcap" : "sqlite3", {"bag_0" + ext, "bag_1" + ext},
                        first.size() + second.size());
    std::vector<Sent> both = first;
    both.insert(both.end(), second.begin(), second.end());

    for (const auto& path : {folder, folder / "metadata.yaml"}) {
      auto r = BagReader::open(path);
      expect_topics(*r, both, format == BagFormat::mcap);
      // Ties across files: the earlier file first; within a file: write order.
      auto got = read_all(*r);
      std::vector<Sent> sorted_both = expected_order(first);
      const auto s2 = expected_order(second);
      sorted_both.insert(sorted_both.end(), s2.begin(), s2.end());
      std::stable_sort(sorted_both.begin(), sorted_both.end(), [](const Sent& a, const Sent& b) { return a.time < b.time; });
      expect_same(got, sorted_both);
      EXPECT_TRUE(r->warnings().empty());
    }
    auto r = BagReader::open(folder);
    r->set_topics({"/planning/route"});
    for (const auto& m : read_all(*r)) EXPECT_EQ(m.topic, "/planning/route");
  }
}

TEST(BagFolder, ErrorsNameTheFolderAndFile) {
  TempDir dir;
  EXPECT_NE(error_of([&] { BagReader::open(dir.path()); }).find("no metadata.yaml"), std::string::npos);
  write_metadata_yaml(dir.path(), "mcap", {"missing_0.mcap"}, 0);
  EXPECT_NE(error_of([&] { BagReader::open(dir.path()); }).find("'missing_0.mcap', which is not a file"),
            std::string::npos);
  {
    std::ofstream y(dir / "metadata.yaml");
    y << "rosbag2_bagfile_information:\n  version: 5\n  relative_file_paths: []\n";
  }
  EXPECT_NE(error_of([&] { BagReader::open(dir.path()); }).find("relative_file_paths"), std::string::npos);
  {
    std::ofstream y(dir / "metadata.yaml");
    y << "rosbag2_bagfile_information:\n  compression_format: zstd\n  compression_mode: FILE\n"
         "  relative_file_paths: [a.db3.zstd]\n";
  }
  EXPECT_NE(error_of([&] { BagReader::open(dir.path()); }).find("compression_format 'zstd'"), std::string::npos);
  {
    std::ofstream y(dir / "metadata.yaml");
    y << "rosbag2_bagfile_information: [unclosed\n";
  }
  EXPECT_NE(error_of([&] { BagReader::open(dir.path()); }).find("metadata.yaml"), std::string::npos);
  const auto mismatch = dir / "other";
  std::filesystem::create_directories(mismatch);
  write_bag(mismatch / "x.mcap", BagFormat::mcap, BagCompression::none, sample_messages(10, 2));
  write_metadata_yaml(mismatch, "mcap", {"x.mcap"}, 99);
  auto r = BagReader::open(mismatch);
  ASSERT_EQ(r->warnings().size(), 1U);
  EXPECT_NE(r->warnings()[0].find("message_count says 99 messages, the files hold 10"), std::string::npos);
}

TEST(BagReader, NotABagIsNamed) {
  TempDir dir;
  {
    std::ofstream f(dir / "x.mcap");
    f << "hello, this is not a bag";
  }
  const auto e = error_of([&] { BagReader::open(dir / "x.mcap"); });
  EXPECT_NE(e.find("x.mcap: not a rosbag2 file"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { BagReader::open(dir / "absent.db3"); }).find("absent.db3: cannot open"), std::string::npos);
}

}  // namespace
