// The XCDR1 primitives: the writer's header, alignment and padding, the reader's byte orders, encapsulation
// kinds, bounds checks and the field path and offset its errors report.

#include <navee/ros/cdr.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "support/error_text.hpp"

namespace {

using namespace navee::ros;
using navee::test::error_of;

TEST(CdrWriter, HeaderAlignmentAndPaddingToFour) {
  CdrWriter w;
  w.write(uint8_t{0xab});  // body 0
  w.write(uint16_t{0x0102});  // body 2 (1 pad)
  w.write(double{1.0});       // body 8 (4 pad)
  w.write_bool(true);         // body 16
  w.write_string("ab");       // body 20 (3 pad): 03 00 00 00 'a' 'b' 00
  const std::vector<uint8_t> bytes = w.finish();
  const std::vector<uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                          // CDR_LE
      0xab, 0x00, 0x02, 0x01,                          // uint8, pad, uint16 LE
      0x00, 0x00, 0x00, 0x00,                          // pad to 8
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // 1.0
      0x01, 0x00, 0x00, 0x00,                          // bool, pad
      0x03, 0x00, 0x00, 0x00, 'a', 'b', 0x00,          // string
      0x00,                                            // pad the message to a multiple of 4
  };
  EXPECT_EQ(bytes, expected);
}

TEST(CdrWriter, EmptyStringIsLengthOneAndNul) {
  CdrWriter w;
  w.write_string("");
  EXPECT_EQ(w.finish(), (std::vector<uint8_t>{0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(CdrWriter, ArraysAlignOnceAndEmptyArraysNotAtAll) {
  CdrWriter w;
  w.write(uint8_t{1});
  const std::vector<double> none;
  w.write_array(std::span<const double>(none));  // rmw_cyclonedds: nothing, not even alignment
  const std::vector<uint32_t> two = {7, 8};
  w.write_array(std::span<const uint32_t>(two));
  EXPECT_EQ(w.finish(), (std::vector<uint8_t>{0, 1, 0, 0, 1, 0, 0, 0, 7, 0, 0, 0, 8, 0, 0, 0}));
}

TEST(CdrReader, ReadsBothByteOrders) {
  const std::vector<uint8_t> le = {0, 1, 0, 0, 0x78, 0x56, 0x34, 0x12, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
  CdrReader a(le, "le");
  EXPECT_FALSE(a.big_endian());
  EXPECT_EQ(a.read<uint32_t>(), 0x12345678U);
  EXPECT_EQ(a.read<double>(), 1.0);
  const std::vector<uint8_t> be = {0, 0, 0, 0, 0x12, 0x34, 0x56, 0x78, 0, 0, 0, 0, 0x3f, 0xf0, 0, 0, 0, 0, 0, 0};
  CdrReader b(be, "be");
  EXPECT_TRUE(b.big_endian());
  EXPECT_EQ(b.read<uint32_t>(), 0x12345678U);
  EXPECT_EQ(b.read<double>(), 1.0);
  EXPECT_EQ(b.remaining(), 0U);
}

TEST(CdrReader, AlignmentIsRelativeToTheBodyNotTheBuffer) {
  // int64 after a uint32: 4 padding bytes at body offset 4, i.e. message offset 8.
  const std::vector<uint8_t> bytes = {0, 1, 0, 0, 1, 0, 0, 0, 0xee, 0xee, 0xee, 0xee, 5, 0, 0, 0, 0, 0, 0, 0};
  CdrReader r(bytes, "m");
  EXPECT_EQ(r.read<uint32_t>(), 1U);
  EXPECT_EQ(r.read<int64_t>(), 5);  // padding content is not checked
  EXPECT_EQ(r.offset(), 20U);
}

TEST(CdrReader, EncapsulationKindsOtherThanCdrAreRefusedByName) {
  const auto header_error = [](std::vector<uint8_t> bytes) { return error_of([&] { CdrReader r(bytes, "sample 3"); }); };
  std::string e = header_error({0x00, 0x07, 0x00, 0x00, 0, 0, 0, 0});
  EXPECT_NE(e.find("sample 3: encapsulation header at byte 0"), std::string::npos) << e;
  EXPECT_NE(e.find("CDR2_LE"), std::string::npos) << e;
  EXPECT_NE(e.find("XCDR2"), std::string::npos) << e;
  for (uint8_t kind = 0x06; kind <= 0x0b; ++kind) {
    e = header_error({0x00, kind, 0x00, 0x00});
    EXPECT_NE(e.find("CDR2"), std::string::npos) << e;
    EXPECT_NE(e.find("XCDR2"), std::string::npos) << e;
  }
  e = header_error({0x00, 0x03, 0x00, 0x00});
  EXPECT_NE(e.find("PL_CDR_LE"), std::string::npos) << e;
  e = header_error({0x00, 0x02, 0x00, 0x00});
  EXPECT_NE(e.find("PL_CDR_BE"), std::string::npos) << e;
  e = header_error({0x12, 0x34, 0x00, 0x00});
  EXPECT_NE(e.find("unknown encapsulation 0x1234"), std::string::npos) << e;
  e = header_error({0x00, 0x01});
  EXPECT_NE(e.find("4-byte encapsulation header"), std::string::npos) << e;
  EXPECT_NE(e.find("only 2 bytes"), std::string::npos) << e;
  EXPECT_NE(header_error({}).find("only 0 bytes"), std::string::npos);
  // The option bytes are ignored (XCDR2 keeps a padding count there; XCDR1 writers send zeros).
  EXPECT_EQ(header_error({0x00, 0x01, 0x00, 0x03}), "");
}

TEST(CdrReader, ErrorsNameSourcePathOffsetAndExpectation) {
  const std::vector<uint8_t> bytes = {0, 1, 0, 0, 1, 0, 0, 0, 2, 0};
  CdrReader r(bytes, "bag.db3 message 17");
  r.push_field("segments");
  r.push_index(2);
  r.push_field("primitives");
  r.push_index(0);
  r.push_field("id");
  EXPECT_EQ(r.path(), "segments[2].primitives[0].id");
  EXPECT_EQ(r.read<uint32_t>(), 1U);
  const std::string e = error_of([&] { (void)r.read<int64_t>(); });
  EXPECT_EQ(e,
            "bag.db3 message 17: segments[2].primitives[0].id at byte 8: expected int64 (8 bytes after 4 alignment "
            "padding), the message has only 2 bytes left (truncated, or not this type)");
}

TEST(CdrReader, ArrayErrorsNameTheFirstMissingElementAtItsOffset) {
  std::vector<uint8_t> bytes = {0, 1, 0, 0};
  bytes.resize(4 + 3 * 8 + 5, 0);  // three doubles and five bytes of the fourth
  CdrReader r(bytes, "odom");
  r.push_field("covariance");
  std::array<double, 36> out{};
  const std::string e = error_of([&] { r.read_array(std::span<double>(out)); });
  EXPECT_NE(e.find("odom: covariance[3] at byte 28: expected float64 (8 bytes)"), std::string::npos) << e;
  EXPECT_NE(e.find("only 5 bytes left"), std::string::npos) << e;
}

TEST(CdrReader, StringsNeedTheirNulAndFitTheMessage) {
  const std::vector<uint8_t> ok = {0, 1, 0, 0, 4, 0, 0, 0, 'm', 'a', 'p', 0};
  EXPECT_EQ(CdrReader(ok, "s").read_string(), "map");
  std::vector<uint8_t> no_nul = ok;
  no_nul.back() = 'x';
  std::string e = error_of([&] { CdrReader(no_nul, "s").read_string(); });
  EXPECT_NE(e.find("at byte 4: expected a NUL after the string's 3 bytes (length prefix 4), found 0x78"),
            std::string::npos)
      << e;
  std::vector<uint8_t> too_long = ok;
  too_long[4] = 0xff;
  too_long[5] = 0xff;
  too_long[6] = 0xff;
  too_long[7] = 0x7f;
  e = error_of([&] { CdrReader(too_long, "s").read_string(); });
  EXPECT_NE(e.find("expected a string of at most 4 bytes (the bytes left), the length prefix says 2147483647"),
            std::string::npos)
      << e;
  // Zero-length prefix: tolerated as the empty string.
  const std::vector<uint8_t> zero = {0, 1, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(CdrReader(zero, "s").read_string(), "");
  // Embedded NULs survive (the length, not the NUL, ends a CDR string).
  const std::vector<uint8_t> embedded = {0, 1, 0, 0, 4, 0, 0, 0, 'a', 0, 'b', 0};
  EXPECT_EQ(CdrReader(embedded, "s").read_string(), std::string("a\0b", 3));
}

TEST(CdrReader, SequenceLengthsAreBoundedByTheBytesLeft) {
  const std::vector<uint8_t> bytes = {0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0};
  CdrReader r(bytes, "m");
  r.push_field("data");
  const std::string e = error_of([&] { (void)r.read_length(1); });
  EXPECT_EQ(e, "m: data at byte 4: expected a sequence length of at most 4 (4 bytes left, at least 1 per element), "
               "found 4294967295");
  const std::vector<uint8_t> fits = {0, 1, 0, 0, 2, 0, 0, 0, 9, 9};
  EXPECT_EQ(CdrReader(fits, "m").read_length(1), 2U);
  EXPECT_NE(error_of([&] { CdrReader(fits, "m").read_length(2); }).find("at most 1 (2 bytes left, at least 2 per"),
            std::string::npos);
}

TEST(CdrReader, BoolsAreZeroOrOne) {
  const std::vector<uint8_t> bytes = {0, 1, 0, 0, 1, 0, 2};
  CdrReader r(bytes, "m");
  EXPECT_TRUE(r.read_bool());
  EXPECT_FALSE(r.read_bool());
  r.push_field("allow_modification");
  const std::string e = error_of([&] { (void)r.read_bool(); });
  EXPECT_NE(e.find("allow_modification at byte 6: expected a bool (0 or 1), found 2"), std::string::npos) << e;
}

TEST(CdrEncapsulation, Names) {
  EXPECT_EQ(encapsulation::name(0x0001), "CDR_LE");
  EXPECT_EQ(encapsulation::name(0x0000), "CDR_BE");
  EXPECT_EQ(encapsulation::name(0x000b), "PL_CDR2_LE");
  EXPECT_EQ(encapsulation::name(0x0042), "");
}

}  // namespace
