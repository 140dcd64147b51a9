// Untrusted bags: truncations at every length, flipped bytes, bad CRCs, bogus lengths and sizes, unknown
// compressions and channels, databases without the rosbag2 tables. Each is a navee::Error naming the file
// and where (or, for a cut-off MCAP recording, the complete records with a warning), never a crash.

#include <navee/ros/bag.hpp>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>

#include "support/error_text.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace navee::ros;
using navee::test::error_of;
using navee::test::TempDir;

std::vector<uint8_t> read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_file(const std::filesystem::path& p, const std::vector<uint8_t>& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::vector<uint8_t> small_mcap(const TempDir& dir, BagCompression compression, size_t chunk_bytes = 300) {
  const auto path = dir / "small.mcap";
  {
    auto w = BagWriter::create(path, BagFormat::mcap, compression, chunk_bytes);
    w->add_topic({"/a", "std_msgs/msg/String", "cdr", "", "string data\n", 0});
    w->add_topic({"/b", "std_msgs/msg/String", "cdr", "", "string data\n", 0});
    for (int i = 0; i < 40; ++i) {
      const std::vector<uint8_t> d(10 + static_cast<size_t>(i % 7), static_cast<uint8_t>(i));
      w->write(i % 2 == 0 ? "/a" : "/b", 100 + i * 5 - (i % 10 == 3 ? 30 : 0), d);
    }
    w->close();
  }
  return read_file(path);
}

struct Outcome {
  std::string error;  // "" when it read to the end
  size_t messages = 0;
  std::vector<std::string> warnings;
};

// Opens and reads everything; anything but navee::Error escapes and fails the test.
Outcome read_mcap(const std::vector<uint8_t>& bytes) {
  Outcome o;
  o.error = error_of([&] {
    auto r = BagReader::open_mcap(bytes, "bad.mcap");
    BagMessage m;
    while (r->next(m)) ++o.messages;
    o.warnings = r->warnings();
  });
  return o;
}

// Offsets of the first Chunk record and of its fields.
struct ChunkAt {
  size_t record, crc, compression, records_len;
};
ChunkAt first_chunk(const std::vector<uint8_t>& b) {
  uint64_t header_len = 0;
  for (int i = 0; i < 8; ++i) header_len |= uint64_t{b[9 + static_cast<size_t>(i)]} << (8 * i);
  const size_t at = 17 + static_cast<size_t>(header_len);
  EXPECT_EQ(b[at], 0x06) << "expected the first chunk right after the header";
  const size_t content = at + 9;
  return {at, content + 24, content + 28, 0};
}

TEST(BagMcapMalformed, EveryTruncationIsAnErrorOrAWarnedPrefix) {
  TempDir dir;
  for (const auto c : {BagCompression::none, BagCompression::zstd, BagCompression::lz4}) {
    const auto bytes = small_mcap(dir, c);
    size_t previous = 0;
    for (size_t n = 0; n < bytes.size(); ++n) {
      const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
      const auto o = read_mcap(cut);
      if (!o.error.empty()) {
        EXPECT_NE(o.error.find("bad.mcap"), std::string::npos) << o.error;
        continue;
      }
      // Read up to the last complete record, with a warning that names an offset.
      ASSERT_FALSE(o.warnings.empty()) << "cut at " << n;
      EXPECT_NE(o.warnings[0].find("offset"), std::string::npos) << o.warnings[0];
      EXPECT_GE(o.messages, previous) << "a longer prefix gives at least the same messages (cut at " << n << ")";
      previous = o.messages;
    }
    EXPECT_EQ(previous, 40U) << "a file cut inside its summary still has all its messages";
    EXPECT_EQ(read_mcap(bytes).messages, 40U);
  }
}

TEST(BagMcapMalformed, CutOffRecordingNamesTheOffset) {
  TempDir dir;
  const auto bytes = small_mcap(dir, BagCompression::zstd);
  const auto chunk = first_chunk(bytes);
  // Cut in the middle of the second chunk: the first chunk's messages come out.
  std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bytes.size() / 2));
  const auto o = read_mcap(cut);
  ASSERT_EQ(o.error, "");
  EXPECT_GT(o.messages, 0U);
  EXPECT_LT(o.messages, 40U);
  ASSERT_EQ(o.warnings.size(), 1U);
  EXPECT_NE(o.warnings[0].find("bad.mcap: truncated at offset "), std::string::npos) << o.warnings[0];
  (void)chunk;
}

TEST(BagMcapMalformed, FlippedBytesNeverCrash) {
  TempDir dir;
  for (const auto c : {BagCompression::none, BagCompression::zstd, BagCompression::lz4}) {
    const auto bytes = small_mcap(dir, c);
    for (size_t i = 0; i < bytes.size(); ++i) {
      for (const uint8_t mask : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xFF}}) {
        auto bad = bytes;
        bad[i] ^= mask;
        read_mcap(bad);  // any outcome but a crash or a foreign exception
      }
    }
  }
}

TEST(BagMcapMalformed, BadChunkCrcIsNamed) {
  TempDir dir;
  auto bytes = small_mcap(dir, BagCompression::none);
  const auto chunk = first_chunk(bytes);
  bytes[chunk.crc] ^= 0x01;
  const auto o = read_mcap(bytes);
  EXPECT_NE(o.error.find("bad.mcap: Chunk at offset " + std::to_string(chunk.record) + ": uncompressed_crc is 0x"),
            std::string::npos)
      << o.error;
}

TEST(BagMcapMalformed, BadSummaryCrcIsNamed) {
  TempDir dir;
  auto bytes = small_mcap(dir, BagCompression::none);
  bytes[bytes.size() - 8 - 4 - 16 - 9 - 3] ^= 0x10;  // inside the last summary offset record
  EXPECT_NE(read_mcap(bytes).error.find("summary_crc is 0x"), std::string::npos);
}

TEST(BagMcapMalformed, UnknownCompressionIsNamed) {
  TempDir dir;
  auto bytes = small_mcap(dir, BagCompression::zstd);
  const auto chunk = first_chunk(bytes);
  bytes[chunk.compression + 4] = 'x';  // "zstd" -> "xstd"
  EXPECT_NE(read_mcap(bytes).error.find("unknown compression 'xstd'"), std::string::npos);
}

TEST(BagMcapMalformed, WrongUncompressedSizeIsNamed) {
  TempDir dir;
  for (const auto c : {BagCompression::zstd, BagCompression::lz4}) {
    for (const uint64_t size : {uint64_t{1}, uint64_t{1} << 31, ~uint64_t{0}}) {
      auto bytes = small_mcap(dir, c);
      const auto chunk = first_chunk(bytes);
      for (int i = 0; i < 8; ++i) bytes[chunk.crc - 8 + static_cast<size_t>(i)] = static_cast<uint8_t>(size >> (8 * i));
      const auto o = read_mcap(bytes);
      EXPECT_NE(o.error.find("Chunk at offset " + std::to_string(chunk.record)), std::string::npos) << o.error;
      EXPECT_TRUE(o.error.find("uncompressed_size") != std::string::npos) << o.error;
    }
  }
}

TEST(BagMcapMalformed, HugeLengthsAreNamed) {
  TempDir dir;
  auto bytes = small_mcap(dir, BagCompression::none);
  const auto chunk = first_chunk(bytes);
  auto bad = bytes;
  for (int i = 0; i < 8; ++i) bad[chunk.record + 1 + static_cast<size_t>(i)] = 0x7F;
  EXPECT_NE(read_mcap(bad).error.find("Chunk record of 9187201950435737471 bytes at offset"), std::string::npos)
      << read_mcap(bad).error;
  // The compression string's length: far beyond the record.
  bad = bytes;
  bad[chunk.compression + 3] = 0x40;
  EXPECT_NE(read_mcap(bad).error.find("field 'compression'"), std::string::npos) << read_mcap(bad).error;
}

TEST(BagMcapMalformed, MessageOnUnknownChannelIsNamed) {
  TempDir dir;
  auto bytes = small_mcap(dir, BagCompression::none, 1 << 20);  // one uncompressed chunk
  const auto chunk = first_chunk(bytes);
  for (size_t k = 0; k < 4; ++k) bytes[chunk.crc + k] = 0;  // no CRC check
  // The first Message record in the chunk's records: after a schema and two channels.
  const size_t records = chunk.compression + 4 + 0 + 8;
  size_t p = records;
  while (bytes[p] != 0x05) {
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= uint64_t{bytes[p + 1 + static_cast<size_t>(i)]} << (8 * i);
    p += 9 + static_cast<size_t>(len);
  }
  bytes[p + 9] = 0xE7;  // channel 999
  bytes[p + 10] = 0x03;
  const auto o = read_mcap(bytes);
  EXPECT_NE(o.error.find("Message record at offset " + std::to_string(p - records) + " of its records: message on channel 999"),
            std::string::npos)
      << o.error;
}

TEST(BagMcapMalformed, NotMcapAndTooShort) {
  EXPECT_NE(read_mcap({}).error.find("too short"), std::string::npos);
  EXPECT_NE(read_mcap({1, 2, 3, 4, 5, 6, 7, 8, 9}).error.find("no MCAP magic"), std::string::npos);
  const std::vector<uint8_t> magic_only = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  EXPECT_NE(read_mcap(magic_only).error.find("no complete Header"), std::string::npos);
}

// ---- db3 ------------------------------------------------------------------------------------------------

void exec(sqlite3* db, const char* sql) { ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql; }

void make_db(const std::filesystem::path& p, const std::vector<const char*>& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
  for (const char* s : sql) exec(db, s);
  sqlite3_close(db);
}

Outcome read_path(const std::filesystem::path& p) {
  Outcome o;
  o.error = error_of([&] {
    auto r = BagReader::open(p);
    BagMessage m;
    while (r->next(m)) ++o.messages;
  });
  return o;
}

TEST(BagDb3Malformed, MissingTablesAndColumnsAreNamed) {
  TempDir dir;
  make_db(dir / "a.db3", {"CREATE TABLE foo(x)"});
  EXPECT_NE(read_path(dir / "a.db3").error.find("a.db3: no 'topics' table: not a rosbag2 sqlite3 bag (tables: foo)"),
            std::string::npos);
  make_db(dir / "b.db3", {"CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT)", "CREATE TABLE messages(id, topic_id, timestamp, data)"});
  EXPECT_NE(read_path(dir / "b.db3").error.find("table 'topics' has no column 'type'"), std::string::npos);
}

TEST(BagDb3Malformed, BadRowsAreNamed) {
  TempDir dir;
  make_db(dir / "a.db3", {"CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT)",
                          "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, data BLOB)",
                          "INSERT INTO topics VALUES (1, '/a', 'std_msgs/msg/String', 'cdr')",
                          "INSERT INTO messages VALUES (1, 1, 5, x'00010000')",
                          "INSERT INTO messages VALUES (2, 7, 6, x'00010000')"});
  EXPECT_NE(read_path(dir / "a.db3").error.find("topic_id 7, which is not in the topics table"), std::string::npos);
  make_db(dir / "b.db3", {"CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT)",
                          "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp, data BLOB)",
                          "INSERT INTO topics VALUES (1, '/a', 'std_msgs/msg/String', 'cdr')",
                          "INSERT INTO messages VALUES (1, 1, 'soon', x'00')"});
  EXPECT_NE(read_path(dir / "b.db3").error.find("messages row 1: timestamp 'soon' is not an integer"), std::string::npos);
}

TEST(BagDb3, ReadsOldAndJazzySchemas) {
  TempDir dir;
  // Eloquent-era: no schema/metadata tables, no offered_qos_profiles.
  make_db(dir / "old.db3", {"CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
                            "serialization_format TEXT NOT NULL)",
                            "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER "
                            "NOT NULL, data BLOB NOT NULL)",
                            "INSERT INTO topics VALUES (1, '/a', 'std_msgs/msg/String', 'cdr')",
                            "INSERT INTO messages VALUES (1, 1, 20, x'0001000003000000')",
                            "INSERT INTO messages VALUES (2, 1, 10, x'00010000')"});
  auto r = BagReader::open(dir / "old.db3");
  ASSERT_EQ(r->topics().size(), 1U);
  EXPECT_EQ(r->topics()[0].offered_qos_profiles, "");
  EXPECT_EQ(r->topics()[0].message_count, 2U);
  BagMessage m;
  ASSERT_TRUE(r->next(m));
  EXPECT_EQ(m.log_time_ns, 10);
  ASSERT_TRUE(r->next(m));
  EXPECT_EQ(m.data.size(), 8U);
  EXPECT_FALSE(r->next(m));
  // Jazzy: type_description_hash and message_definitions.
  make_db(dir / "jazzy.db3",
          {"CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL)",
           "INSERT INTO schema VALUES (4, 'jazzy')",
           "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL)",
           "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT "
           "NOT NULL,offered_qos_profiles TEXT NOT NULL,type_description_hash TEXT NOT NULL)",
           "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,"
           "encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL)",
           "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB "
           "NOT NULL)",
           "INSERT INTO topics VALUES (1, '/a', 'std_msgs/msg/String', 'cdr', '- depth: 1', 'RIHS01_00')",
           "INSERT INTO message_definitions VALUES (1, 'std_msgs/msg/String', 'ros2msg', 'string data', 'RIHS01_00')",
           "INSERT INTO messages VALUES (1, 1, 10, x'00010000')"});
  r = BagReader::open(dir / "jazzy.db3");
  ASSERT_EQ(r->topics().size(), 1U);
  EXPECT_EQ(r->topics()[0].message_definition, "string data");
  EXPECT_EQ(r->topics()[0].offered_qos_profiles, "- depth: 1");
}

TEST(BagDb3Malformed, TruncatedAndFlippedFilesAreErrorsNotCrashes) {
  TempDir dir;
  {
    auto w = BagWriter::create(dir / "good.db3", BagFormat::sqlite3);
    w->add_topic({"/a", "std_msgs/msg/String", "cdr", "", "", 0});
    for (int i = 0; i < 200; ++i) w->write("/a", i, std::vector<uint8_t>(50, static_cast<uint8_t>(i)));
    w->close();
  }
  const auto bytes = read_file(dir / "good.db3");
  ASSERT_EQ(read_path(dir / "good.db3").messages, 200U);
  const auto bad = dir / "bad.db3";
  for (size_t n = 0; n < bytes.size(); n += n < 200 ? 7 : 509) {
    write_file(bad, std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n)));
    const auto o = read_path(bad);  // an error or a partial read, never a crash
    if (!o.error.empty()) {
      EXPECT_NE(o.error.find("bad.db3"), std::string::npos) << o.error;
    }
  }
  for (size_t i = 0; i < bytes.size(); i += 97) {
    auto flipped = bytes;
    flipped[i] ^= 0xFF;
    write_file(bad, flipped);
    const auto o = read_path(bad);
    if (!o.error.empty()) {
      EXPECT_NE(o.error.find("bad.db3"), std::string::npos) << o.error;
    }
  }
}

}  // namespace
