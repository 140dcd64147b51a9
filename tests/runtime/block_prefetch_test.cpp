// Pre-switching pages in exactly the blocks it should: after the file is dropped from the page cache,
// asking for depth D reads blocks [known, D) and nothing deeper (mincore reports residency).

#include "support/page_cache.hpp"
#include "support/temp_dir.hpp"

#include <navee/model/random_llama.hpp>
#include <navee/runtime/block_prefetch.hpp>

#include <gtest/gtest.h>

namespace navee::runtime {
namespace {

TEST(BlockPrefetch, PagesInOnlyTheMissingBlocksUpToTheRequestedDepth) {
  // On disk (not tmpfs), so the page cache can be dropped; blocks of ~12 MiB dwarf kernel read-around.
  const auto dir = std::filesystem::path(NAVEE_BINARY_DIR) / "block-prefetch-test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "model.gguf";
  ASSERT_TRUE(test::write_cold_paging_model(path));
  auto model = LlamaModel::load(path);
  if (BlockPrefetcher::block_residency(*model, 5) > 0.5)
    GTEST_SKIP() << "this filesystem keeps " << path << " cached after POSIX_FADV_DONTNEED; residency cannot be observed";
  for (int b = 0; b < 6; ++b) EXPECT_LT(BlockPrefetcher::block_residency(*model, b), 0.05) << "block " << b;

  BlockPrefetcher p(model);
  p.note_used(2);  // blocks 0 and 1 "ran": the prefetcher must not read them again
  EXPECT_EQ(p.ready_depth(), 2);
  EXPECT_EQ(p.request(4), 2);
  p.wait();
  EXPECT_EQ(p.paged_blocks(), (std::vector<int>{2, 3}));
  EXPECT_EQ(p.ready_depth(), 4);
  for (int b = 0; b < 2; ++b) EXPECT_LT(BlockPrefetcher::block_residency(*model, b), 0.05) << "block " << b << " re-read";
  for (int b = 2; b < 4; ++b) EXPECT_GT(BlockPrefetcher::block_residency(*model, b), 0.95) << "block " << b << " not paged in";
  for (int b = 4; b < 6; ++b) EXPECT_LT(BlockPrefetcher::block_residency(*model, b), 0.05) << "block " << b << " read too early";

  EXPECT_EQ(p.request(3), 0);  // nothing missing below 3
  EXPECT_EQ(p.request(99), 2); // clamped to the model's 6 blocks
  p.wait();
  EXPECT_EQ(p.paged_blocks(), (std::vector<int>{2, 3, 4, 5}));
  for (int b = 4; b < 6; ++b) EXPECT_GT(BlockPrefetcher::block_residency(*model, b), 0.95) << "block " << b;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace navee::runtime
