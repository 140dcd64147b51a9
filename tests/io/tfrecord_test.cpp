// TFRecord framing: CRC32C against its published check value, records read back as written (from memory
// and from a file), the shared Waymo fixture's framing, and every kind of damage — a bad length CRC, a
// bad data CRC, a file cut inside a header or inside the data — as an error that names the file, the
// record and its byte offset, or with skip_bad as a warning after which reading goes on.

#include <navee/core/error.hpp>
#include <navee/io/tfrecord.hpp>

#include "support/error_text.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

// A namespace of this file's own: its helpers cannot clash with other files' in a unity build.
namespace navee::tfrecord_test {

using test::error_of;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string three_records() { return tfrecord_frame("first") + tfrecord_frame("") + tfrecord_frame(std::string(300, 'x')); }
// Byte offsets of the three records above: 5 + 16 = 21, 0 + 16 = 16.
constexpr uint64_t kSecond = 21, kThird = 37;

std::vector<std::string> read_all(TfRecordReader& reader) {
  std::vector<std::string> out;
  std::string data;
  while (reader.next(data)) out.push_back(data);
  return out;
}

TEST(Crc32c, MatchesTheCheckValueAndContinues) {
  EXPECT_EQ(crc32c("123456789"), 0xE3069283u);  // the CRC-32C check value
  EXPECT_EQ(crc32c(""), 0u);
  // 32 zero bytes and 32 0xFF bytes: the iSCSI test vectors (RFC 3720, B.4).
  EXPECT_EQ(crc32c(std::string(32, '\0')), 0x8A9136AAu);
  EXPECT_EQ(crc32c(std::string(32, '\xff')), 0x62A8AB43u);
  // Any split gives the same CRC as one pass (the 8-byte loop and the byte tail agree).
  const std::string text = "The quick brown fox jumps over the lazy dog, twice: the quick brown fox.";
  for (size_t cut = 0; cut <= text.size(); ++cut) {
    EXPECT_EQ(crc32c(text.substr(cut), crc32c(text.substr(0, cut))), crc32c(text)) << cut;
  }
  EXPECT_EQ(mask_crc32c(0), 0xa282ead8u);
  EXPECT_EQ(mask_crc32c(0x00008000u), 0xa282ead9u);  // bit 15 rotates to bit 0
}

TEST(TfRecord, FramingIsLengthCrcDataCrc) {
  const std::string r = tfrecord_frame("abc");
  ASSERT_EQ(r.size(), 3u + 16u);
  EXPECT_EQ(r.substr(0, 8), std::string("\x03\0\0\0\0\0\0\0", 8));
  const auto u32 = [&](size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(r[at + static_cast<size_t>(i)]);
    return v;
  };
  EXPECT_EQ(u32(8), mask_crc32c(crc32c(r.substr(0, 8))));
  EXPECT_EQ(r.substr(12, 3), "abc");
  EXPECT_EQ(u32(15), mask_crc32c(crc32c("abc")));
}

TEST(TfRecord, ReadsRecordsBackWithTheirOffsets) {
  const std::string bytes = three_records();
  TfRecordReader reader(bytes, "mem.tfrecord");
  std::string data;
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(data, "first");
  EXPECT_EQ(reader.record_offset(), 0u);
  EXPECT_EQ(reader.record_index(), 0);
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(data, "");
  EXPECT_EQ(reader.record_offset(), kSecond);
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(data, std::string(300, 'x'));
  EXPECT_EQ(reader.record_offset(), kThird);
  EXPECT_EQ(reader.record_index(), 2);
  EXPECT_FALSE(reader.next(data));
  EXPECT_FALSE(reader.next(data));
  EXPECT_EQ(reader.position(), bytes.size());
  EXPECT_TRUE(reader.warnings().empty());

  TfRecordReader empty(std::string_view(), "empty.tfrecord");
  EXPECT_FALSE(empty.next(data));
}

TEST(TfRecord, ReadsAFileAndNamesItInErrors) {
  test::TempDir dir;
  const auto path = dir / "seg.tfrecord";
  std::string bytes = three_records();
  std::ofstream(path, std::ios::binary) << bytes;
  TfRecordReader reader(path);
  EXPECT_EQ(reader.file_size(), bytes.size());
  EXPECT_EQ(read_all(reader), (std::vector<std::string>{"first", "", std::string(300, 'x')}));

  bytes[kThird + 12 + 100] ^= 0x01;  // a data byte of the third record
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const std::string e = error_of([&] {
    TfRecordReader r(path);
    read_all(r);
  });
  EXPECT_TRUE(contains(e, path.string() + ": record 2 at byte offset 37: data CRC mismatch")) << e;

  const std::string missing = error_of([&] { TfRecordReader r(dir / "missing.tfrecord"); });
  EXPECT_TRUE(contains(missing, "missing.tfrecord: cannot open the TFRecord file")) << missing;
}

TEST(TfRecord, BadLengthCrcIsAnErrorAtItsOffset) {
  for (const size_t byte : {size_t{0}, size_t{7}, size_t{8}, size_t{11}}) {  // the length itself, or its CRC
    std::string bytes = three_records();
    bytes[kSecond + byte] ^= 0x20;
    const std::string e = error_of([&] {
      TfRecordReader r(bytes, "seg.tfrecord");
      read_all(r);
    });
    EXPECT_TRUE(contains(e, "seg.tfrecord: record 1 at byte offset 21: length CRC mismatch (stored 0x")) << byte << ": " << e;
    EXPECT_TRUE(contains(e, "the file is corrupt or not a TFRecord file")) << e;
  }
}

TEST(TfRecord, BadDataCrcIsAnErrorAtItsOffset) {
  std::string bytes = three_records();
  bytes[12 + 2] = 'X';  // "fiXst"
  TfRecordReader reader(bytes, "seg.tfrecord");
  std::string data;
  const std::string e = error_of([&] { reader.next(data); });
  EXPECT_TRUE(contains(e, "seg.tfrecord: record 0 at byte offset 0: data CRC mismatch (stored 0x")) << e;
  EXPECT_TRUE(contains(e, "over its 5 data bytes")) << e;

  std::string crc = three_records();
  crc[kSecond + 12] ^= 0x01;  // the empty record's data CRC itself
  const std::string e2 = error_of([&] {
    TfRecordReader r(crc, "seg.tfrecord");
    read_all(r);
  });
  EXPECT_TRUE(contains(e2, "record 1 at byte offset 21: data CRC mismatch")) << e2;
}

TEST(TfRecord, TruncatedFilesAreErrorsAtTheCutRecord) {
  const std::string bytes = three_records();
  struct Cut {
    size_t size;
    std::string expected;
  };
  const std::vector<Cut> cuts = {
      {kThird + 5, "record 2 at byte offset 37: truncated record: its header needs 12 bytes, the file ends 5 bytes after its start"},
      {kThird + 12, "record 2 at byte offset 37: truncated record: its length 300 needs 316 bytes with the header and the data "
                    "CRC, the file ends 12 bytes after its start"},
      {bytes.size() - 1, "record 2 at byte offset 37: truncated record: its length 300"},
      {kSecond + 15, "record 1 at byte offset 21: truncated record: its length 0"},
  };
  for (const Cut& cut : cuts) {
    const std::string part = bytes.substr(0, cut.size);
    std::vector<std::string> got;
    const std::string e = error_of([&] {
      TfRecordReader r(part, "cut.tfrecord");
      std::string data;
      while (r.next(data)) got.push_back(data);
    });
    EXPECT_TRUE(contains(e, "cut.tfrecord: " + cut.expected)) << cut.size << ": " << e;
    EXPECT_FALSE(got.empty()) << "the records before the cut are read";
  }
}

TEST(TfRecord, SkipBadPassesOverADataCrcErrorAndCountsIt) {
  std::string bytes = three_records();
  bytes[kThird + 12] ^= 0x01;
  bytes[12] ^= 0x01;
  TfRecordReader reader(bytes, "seg.tfrecord", {.skip_bad = true});
  EXPECT_EQ(read_all(reader), (std::vector<std::string>{""}));
  ASSERT_EQ(reader.warnings().size(), 2u);
  EXPECT_EQ(reader.warnings()[0].index, 0);
  EXPECT_EQ(reader.warnings()[0].offset, 0u);
  EXPECT_EQ(reader.warnings()[1].index, 2);
  EXPECT_EQ(reader.warnings()[1].offset, kThird);
  EXPECT_TRUE(contains(reader.warnings()[1].what, "data CRC mismatch")) << reader.warnings()[1].what;
}

TEST(TfRecord, SkipBadFindsTheNextGoodRecordAfterABadLength) {
  std::string bytes = three_records();
  bytes[0] ^= 0x40;  // the first record's length: 5 becomes 69, its CRC no longer matches
  TfRecordReader reader(bytes, "seg.tfrecord", {.skip_bad = true});
  std::string data;
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(data, "");
  EXPECT_EQ(reader.record_offset(), kSecond);
  EXPECT_EQ(reader.record_index(), 1);
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(data, std::string(300, 'x'));
  EXPECT_FALSE(reader.next(data));
  ASSERT_EQ(reader.warnings().size(), 1u);
  EXPECT_EQ(reader.warnings()[0].offset, 0u);
  EXPECT_TRUE(contains(reader.warnings()[0].what, "length CRC mismatch")) << reader.warnings()[0].what;
  EXPECT_TRUE(contains(reader.warnings()[0].what, "skipped 21 bytes to the next good record at byte offset 21"))
      << reader.warnings()[0].what;
}

TEST(TfRecord, SkipBadOnGarbageAndTruncationEndsWithAWarning) {
  const std::string garbage = "this is not a TFRecord file, only some text that is long enough";
  TfRecordReader reader(garbage, "notes.txt", {.skip_bad = true});
  EXPECT_TRUE(read_all(reader).empty());
  ASSERT_EQ(reader.warnings().size(), 1u);
  EXPECT_TRUE(contains(reader.warnings()[0].what, "no good record after it, the last 63 bytes skipped")) << reader.warnings()[0].what;

  // A header whose CRC checks out but whose length runs past the end of the file is no place to resume.
  const std::string lying = garbage + tfrecord_frame(std::string(1000, 'z')).substr(0, 12) + "tail";
  TfRecordReader liar(lying, "liar.bin", {.skip_bad = true});
  EXPECT_TRUE(read_all(liar).empty());
  ASSERT_EQ(liar.warnings().size(), 1u);
  EXPECT_TRUE(contains(liar.warnings()[0].what, "no good record after it")) << liar.warnings()[0].what;

  const std::string bytes = three_records();
  const std::string cut = bytes.substr(0, bytes.size() - 3);
  TfRecordReader truncated(cut, "cut.tfrecord", {.skip_bad = true});
  EXPECT_EQ(read_all(truncated).size(), 2u);
  ASSERT_EQ(truncated.warnings().size(), 1u);
  EXPECT_EQ(truncated.warnings()[0].offset, kThird);
  EXPECT_TRUE(contains(truncated.warnings()[0].what, "truncated record")) << truncated.warnings()[0].what;
}

TEST(TfRecord, SharedWaymoFixtureFraming) {
  NAVEE_REQUIRE_SHARED("fixtures/waymo/sample.tfrecord");
  TfRecordReader reader(test::shared_path("fixtures/waymo/sample.tfrecord"));
  EXPECT_EQ(reader.file_size(), 342913u);
  const std::vector<uint64_t> record_bytes = {128257, 85892, 128764};  // sample_truth.json
  std::string data;
  uint64_t offset = 0;
  for (const uint64_t n : record_bytes) {
    ASSERT_TRUE(reader.next(data));
    EXPECT_EQ(reader.record_offset(), offset);
    EXPECT_EQ(data.size() + 16, n);
    offset += n;
  }
  EXPECT_FALSE(reader.next(data));
  EXPECT_TRUE(reader.warnings().empty());
}

}  // namespace navee::tfrecord_test
