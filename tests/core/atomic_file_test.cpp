// Atomic output files: whole or not at all, no temporaries left behind.

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>

#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

TEST(AtomicFile, ReplacesAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / ("navee_atomic_file_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "out.txt";
  navee::write_text_file_atomically(file, "first");
  navee::write_text_file_atomically(file, "second");
  EXPECT_EQ(navee::test::read_text_file(file), "second");
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1U);
  EXPECT_THROW(navee::write_text_file_atomically(dir / "missing" / "x.txt", "x"), navee::Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
