// Deterministic splits: the same id always lands in the same split, the shares follow the fractions, the
// seed reshuffles, and bad fractions are refused.

#include <navee/core/error.hpp>
#include <navee/io/manifest.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace navee {
namespace {

std::string id(int i) { return fmt::format("coda/{:04d}/{}", i / 7, i % 7); }

TEST(Split, SameIdSameSplitAcrossCalls) {
  const SplitFractions f{0.5, 0.25, 0.25};
  for (int i = 0; i < 2000; ++i) {
    const Split first = split_for_id(id(i), f, 17);
    for (int repeat = 0; repeat < 3; ++repeat) ASSERT_EQ(split_for_id(id(i), f, 17), first) << id(i);
  }
}

// The hash is part of the manifest format: changing it would silently move records of every existing
// manifest between splits. These assignments (0 train, 1 calibration, 2 test) come from an independent
// Python transcription of the rule documented in docs/datasets.md (FNV-1a over the seed's 8 little-endian
// bytes then the id, splitmix64 finalizer, top 53 bits / 2^53 against the cumulative fractions).
TEST(Split, AssignmentsArePinned) {
  std::string got;
  for (int i = 0; i < 24; ++i) got += static_cast<char>('0' + static_cast<int>(split_for_id(id(i))));
  std::string seeded;
  for (int i = 0; i < 24; ++i) seeded += static_cast<char>('0' + static_cast<int>(split_for_id(id(i), {}, 42)));
  EXPECT_EQ(got, "010020220000211001000000");
  EXPECT_EQ(seeded, "021122000021000010020010");
}

TEST(Split, SharesFollowTheFractions) {
  for (const SplitFractions f : {SplitFractions{0.6, 0.2, 0.2}, SplitFractions{0.1, 0.3, 0.6}, SplitFractions{0.8, 0.2, 0.0}}) {
    for (const uint64_t seed : {0ULL, 1ULL, 0xdeadbeefULL}) {
      int counts[3] = {};
      constexpr int n = 10000;
      for (int i = 0; i < n; ++i) ++counts[static_cast<int>(split_for_id(id(i), f, seed))];
      SCOPED_TRACE(fmt::format("fractions {}/{}/{} seed {}", f.train, f.calibration, f.test, seed));
      EXPECT_NEAR(counts[0] / double(n), f.train, 0.02);
      EXPECT_NEAR(counts[1] / double(n), f.calibration, 0.02);
      EXPECT_NEAR(counts[2] / double(n), f.test, 0.02);
      if (f.test == 0.0) {
        EXPECT_EQ(counts[2], 0);
      }
    }
  }
}

TEST(Split, TheSeedReshuffles) {
  int moved = 0;
  for (int i = 0; i < 1000; ++i) moved += split_for_id(id(i), {}, 0) != split_for_id(id(i), {}, 1) ? 1 : 0;
  // Independent draws with shares 0.6/0.2/0.2 disagree with probability 1 - 0.44 = 0.56.
  EXPECT_GT(moved, 450);
  EXPECT_LT(moved, 670);
}

TEST(Split, AllInOneSplit) {
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(split_for_id(id(i), {1, 0, 0}), Split::Train);
    EXPECT_EQ(split_for_id(id(i), {0, 1, 0}), Split::Calibration);
    EXPECT_EQ(split_for_id(id(i), {0, 0, 1}), Split::Test);
  }
}

TEST(Split, BadFractionsAreRefused) {
  EXPECT_THROW(split_for_id("a", {0.5, 0.5, 0.5}), Error);
  EXPECT_THROW(split_for_id("a", {-0.2, 0.6, 0.6}), Error);
  EXPECT_THROW(split_for_id("a", {std::nan(""), 0.5, 0.5}), Error);
  EXPECT_THROW(validate_split_fractions({0.2, 0.2, 0.2}), Error);
  EXPECT_NO_THROW(validate_split_fractions({0.7, 0.2, 0.1}));
}

TEST(Split, NamesAndAliases) {
  EXPECT_EQ(split_name(Split::Train), "train");
  EXPECT_EQ(split_name(Split::Calibration), "calibration");
  EXPECT_EQ(split_name(Split::Test), "test");
  for (const Split s : {Split::Train, Split::Calibration, Split::Test}) EXPECT_EQ(split_from_name(split_name(s)), s);
  EXPECT_EQ(split_from_name("calib"), Split::Calibration);
  EXPECT_EQ(split_from_name("val"), Split::Calibration);
  EXPECT_EQ(split_from_name("dev"), std::nullopt);
  EXPECT_EQ(split_from_name(""), std::nullopt);
}

}  // namespace
}  // namespace navee
