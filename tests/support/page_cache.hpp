#pragma once
// Dropping a file from the page cache, for the tests that observe which weight pages were read (mincore).

#include <navee/model/random_llama.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>

namespace navee::test {

// False when the file cannot be opened or the kernel refuses the advice.
inline bool evict_from_page_cache(const std::filesystem::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd < 0) return false;
  ::fdatasync(fd);
  const bool ok = ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED) == 0;
  ::close(fd);
  return ok;
}

// A 6-block model on disk whose blocks (~12 MiB each) dwarf the kernel's read-around, written and then
// dropped from the page cache: what the paging tests observe. False when the cache cannot be dropped.
inline bool write_cold_paging_model(const std::filesystem::path& path) {
  RandomLlamaSpec spec;
  spec.n_embd = 512;
  spec.n_ff = 2048;
  spec.n_head = 8;
  spec.n_head_kv = 8;
  spec.n_layer = 6;
  spec.n_vocab = 256;
  write_random_llama(path, spec);
  return evict_from_page_cache(path);
}

}  // namespace navee::test
