#pragma once
// Dropping a file from the page cache, for the tests that observe which weight pages were read (mincore).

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

}  // namespace navee::test
