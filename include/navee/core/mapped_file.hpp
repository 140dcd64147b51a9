#pragma once
// A read-only memory map of a whole file. Pages are read by the kernel on first touch, which is what makes
// tensor loading lazy. Speculative read-ahead is switched off for the map (a sequential sweep through
// block K-1 would otherwise pull in block K); users say what they will read with prefetch_pages().

#include <cstddef>
#include <filesystem>
#include <span>

namespace navee {

class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path);  // throws navee::Error naming the path
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::byte> bytes() const { return {static_cast<const std::byte*>(data_), size_}; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  void* data_ = nullptr;
  size_t size_ = 0;
};

// Asks the kernel to read these mapped pages now, in large requests (MADV_WILLNEED); returns at once.
void prefetch_pages(std::span<const std::byte> bytes);

// Reads one byte of every page (after prefetch_pages' advice), so that it returns only when all of them
// are in memory and mapped: what a background page-in waits on, so that a later reader takes no fault.
void touch_pages(std::span<const std::byte> bytes);

// Share of the pages spanned by `bytes` that are resident in memory (mincore: for a file mapping, in the
// page cache), in [0, 1]; -1 when the kernel cannot say.
double resident_fraction(std::span<const std::byte> bytes);

}  // namespace navee
