#pragma once
// A read-only memory map of a whole file. Pages are read by the kernel on first touch, which is what makes
// tensor loading lazy.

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

}  // namespace navee
