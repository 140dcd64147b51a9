#include <navee/core/error.hpp>
#include <navee/core/mapped_file.hpp>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace navee {

MappedFile::MappedFile(const std::filesystem::path& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("{}: cannot open: {}", path.string(), std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    fail("{}: cannot stat: {}", path.string(), std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    fail("{}: not a regular file", path.string());
  }
  size_ = static_cast<size_t>(st.st_size);
  if (size_ > 0) {
    data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (data_ == MAP_FAILED) {
      const int e = errno;
      data_ = nullptr;
      ::close(fd);
      fail("{}: cannot map {} bytes: {}", path.string(), size_, std::strerror(e));
    }
  }
  ::close(fd);  // the mapping keeps the file alive
  // Without this, faults while reading one tensor read ahead into the next ones (megabytes with the
  // default read-ahead), so blocks past the exit would be read from disk after all.
  if (data_ != nullptr) ::madvise(data_, size_, MADV_RANDOM);
}

void prefetch_pages(std::span<const std::byte> bytes) {
  if (bytes.empty()) return;
  const auto page = static_cast<uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<uintptr_t>(bytes.data()) & ~(page - 1);
  const auto end = reinterpret_cast<uintptr_t>(bytes.data()) + bytes.size();
  // Advice only: a failure costs speed, never correctness.
  ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_WILLNEED);
}

namespace {
struct PageRange {
  uintptr_t begin = 0, end = 0, page = 0;
};
PageRange page_range(std::span<const std::byte> bytes) {
  const auto page = static_cast<uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<uintptr_t>(bytes.data()) & ~(page - 1);
  const auto end = (reinterpret_cast<uintptr_t>(bytes.data()) + bytes.size() + page - 1) & ~(page - 1);
  return {begin, end, page};
}
}  // namespace

void touch_pages(std::span<const std::byte> bytes) {
  if (bytes.empty()) return;
  prefetch_pages(bytes);
  const PageRange r = page_range(bytes);
  // One read per page, inside the span (its first page may start before it): volatile so that it is done.
  unsigned sum = 0;
  const auto* first = reinterpret_cast<const volatile unsigned char*>(bytes.data());
  const uintptr_t base = reinterpret_cast<uintptr_t>(bytes.data());
  for (uintptr_t p = r.begin; p < r.end; p += r.page) {
    const uintptr_t at = p < base ? base : p;
    if (at - base >= bytes.size()) break;
    sum += first[at - base];
  }
  (void)sum;
}

double resident_fraction(std::span<const std::byte> bytes) {
  if (bytes.empty()) return 1.0;
  const PageRange r = page_range(bytes);
  std::vector<unsigned char> vec((r.end - r.begin) / r.page);
  if (::mincore(reinterpret_cast<void*>(r.begin), r.end - r.begin, vec.data()) != 0) return -1;
  size_t n = 0;
  for (unsigned char v : vec) n += v & 1u;
  return static_cast<double>(n) / static_cast<double>(vec.size());
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(data_, size_);
}

}  // namespace navee
