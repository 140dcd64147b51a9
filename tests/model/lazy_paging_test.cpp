// "Blocks deeper than the deepest exit in use are never read": after the file is evicted from the page
// cache, loading the model and running a session that exits at K must leave the pages of blocks K and
// deeper out of memory (mincore reports the file's page-cache residency).

#include "support/page_cache.hpp"
#include "support/temp_dir.hpp"

#include <navee/core/mapped_file.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/random_llama.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <string>
#include <vector>

namespace navee {
namespace {

double block_residency(const gguf::Reader& f, int block) {
  double sum = 0;
  int n = 0;
  for (const char* t : {"attn_q", "attn_k", "attn_v", "attn_output", "ffn_gate", "ffn_up", "ffn_down"}) {
    const auto& info = f.require_tensor(fmt::format("blk.{}.{}.weight", block, t));
    sum += resident_fraction(f.tensor_data(info));
    ++n;
  }
  return sum / n;
}

TEST(LazyPaging, BlocksBeyondTheExitAreNeverRead) {
  // On disk (not tmpfs), so the page cache can be dropped. Blocks of ~12 MiB dwarf kernel read-around.
  const auto dir = std::filesystem::path(NAVEE_BINARY_DIR) / "lazy-paging-test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "model.gguf";
  ASSERT_TRUE(test::write_cold_paging_model(path));

  auto file = gguf::Reader::open(path);
  if (block_residency(*file, 5) > 0.5)
    GTEST_SKIP() << "this filesystem keeps " << path << " cached after POSIX_FADV_DONTNEED; residency cannot be observed";
  auto model = LlamaModel::from_reader(file);  // validates every tensor, touches no weight
  for (int b = 0; b < 6; ++b) EXPECT_LT(block_residency(*file, b), 0.05) << "block " << b << " read at load";

  SessionOptions opt;
  opt.max_depth = 2;
  opt.n_threads = 1;
  DecoderSession s(model, opt);
  const std::vector<int32_t> prompt{1, 2, 3, 4};
  s.eval_tokens(prompt);
  for (int b = 0; b < 2; ++b) EXPECT_GT(block_residency(*file, b), 0.9) << "block " << b << " should have been read";
  for (int b = 2; b < 6; ++b) EXPECT_LT(block_residency(*file, b), 0.05) << "block " << b << " was read";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace navee
