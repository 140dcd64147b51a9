// navee's MCAP code against an independent implementation, foxglove's @mcap/core (npm): a file it wrote
// (tests/ros/data/foxglove_written.mcap, lz4 and uncompressed chunks, see tests/ros/data/README.md) read
// by navee, and navee-written files read by @mcap/core (when node and the package are installed).

#include <navee/ros/bag.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "support/run_command.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace navee::ros;
using nlohmann::json;

const std::filesystem::path kData = std::filesystem::path(NAVEE_SOURCE_DIR) / "tests" / "ros" / "data";

std::string hex(const std::vector<uint8_t>& bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (const uint8_t b : bytes) {
    s += kDigits[b >> 4];
    s += kDigits[b & 15];
  }
  return s;
}

TEST(BagFoxglove, ReadsTheFileFoxglovesWriterWrote) {
  std::ifstream in(kData / "foxglove_written.json");
  ASSERT_TRUE(in) << "missing fixture " << (kData / "foxglove_written.json");
  const json want = json::parse(in);
  auto r = BagReader::open(kData / "foxglove_written.mcap");
  EXPECT_TRUE(r->warnings().empty());
  ASSERT_EQ(r->topics().size(), want["topics"].size());
  for (size_t i = 0; i < r->topics().size(); ++i) {
    const auto& t = r->topics()[i];
    const auto& w = want["topics"][i];
    EXPECT_EQ(t.name, w["name"]);
    EXPECT_EQ(t.type, w["type"]);
    EXPECT_EQ(t.serialization_format, w["serialization_format"]);
    EXPECT_EQ(t.offered_qos_profiles, w["offered_qos_profiles"]);
    EXPECT_EQ(t.message_definition, w["message_definition"]);
    EXPECT_EQ(t.message_count, w["message_count"].get<uint64_t>());
  }
  std::vector<json> messages(want["messages"].begin(), want["messages"].end());
  std::stable_sort(messages.begin(), messages.end(), [](const json& a, const json& b) {
    return std::stoll(a["log_time"].get<std::string>()) < std::stoll(b["log_time"].get<std::string>());
  });
  BagMessage m;
  for (const auto& w : messages) {
    ASSERT_TRUE(r->next(m));
    EXPECT_EQ(m.topic->name, w["topic"]);
    EXPECT_EQ(std::to_string(m.log_time_ns), w["log_time"]);
    EXPECT_EQ(hex(m.data), w["data"]);
  }
  EXPECT_FALSE(r->next(m));
}

std::filesystem::path npm_dir() {
  const char* env = std::getenv("NAVEE_NPM_DIR");
  return env != nullptr && *env != '\0' ? std::filesystem::path(env) : std::filesystem::path("/tmp/npm-mcap");
}

TEST(BagFoxglove, FoxglovesReaderReadsWhatNaveeWrote) {
  const auto npm = npm_dir();
  for (const char* pkg : {"@mcap/core", "lz4js", "fzstd"}) {
    if (!std::filesystem::exists(npm / "node_modules" / pkg))
      GTEST_SKIP() << "npm package " << pkg << " not in " << npm
                   << "/node_modules (npm install --prefix /tmp/npm-mcap @mcap/core lz4js fzstd, or set NAVEE_NPM_DIR)";
  }
  if (navee::test::run_program("/bin/sh", {"-c", "command -v node"}).exit_code != 0) GTEST_SKIP() << "node is not installed";

  navee::test::TempDir dir;
  for (const auto compression : {BagCompression::none, BagCompression::zstd, BagCompression::lz4}) {
    const auto path = dir / "navee.mcap";
    struct Sent {
      std::string topic;
      int64_t time;
      std::vector<uint8_t> data;
    };
    std::vector<Sent> sent;
    {
      auto w = BagWriter::create(path, BagFormat::mcap, compression, 512);
      w->add_topic({"/a", "std_msgs/msg/String", "cdr", "- depth: 1\n", "string data\n", 0});
      w->add_topic({"/b", "nav_msgs/msg/Odometry", "cdr", "", "", 0});
      for (int i = 0; i < 60; ++i) {
        const int64_t t = 1000 + i * 10 - (i % 9 == 4 ? 200 : 0);
        std::vector<uint8_t> d(8 + static_cast<size_t>(i % 13), static_cast<uint8_t>(i));
        w->write(i % 3 == 0 ? "/b" : "/a", t, d);
        sent.push_back({i % 3 == 0 ? "/b" : "/a", t, d});
      }
      w->close();
    }
    const auto run = navee::test::run_program("node", {(std::filesystem::path(NAVEE_SOURCE_DIR) / "tests/ros/make_mcap_fixture.mjs").string(), "check",
                                               path.string()},
                                              navee::test::Stderr::Merge);
    ASSERT_EQ(run.exit_code, 0) << run.out;
    const json got = json::parse(run.out);
    EXPECT_EQ(got["profile"], "ros2");
    EXPECT_GT(got["chunk_count"].get<int>(), 1);
    EXPECT_EQ(got["statistics_message_count"], "60");
    ASSERT_EQ(got["channels"].size(), 2U);
    EXPECT_EQ(got["channels"][0]["topic"], "/a");
    EXPECT_EQ(got["channels"][0]["schema_name"], "std_msgs/msg/String");
    EXPECT_EQ(got["channels"][0]["schema_encoding"], "ros2msg");
    EXPECT_EQ(got["channels"][0]["schema"], "string data\n");
    EXPECT_EQ(got["channels"][0]["message_encoding"], "cdr");
    EXPECT_EQ(got["channels"][0]["offered_qos_profiles"], "- depth: 1\n");
    std::stable_sort(sent.begin(), sent.end(), [](const Sent& a, const Sent& b) { return a.time < b.time; });
    ASSERT_EQ(got["messages"].size(), sent.size());
    for (size_t i = 0; i < sent.size(); ++i) {
      EXPECT_EQ(got["messages"][i]["topic"], sent[i].topic);
      EXPECT_EQ(got["messages"][i]["log_time"], std::to_string(sent[i].time));
      EXPECT_EQ(got["messages"][i]["data"], hex(sent[i].data));
    }
  }
}

}  // namespace
