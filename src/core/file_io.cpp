#include <navee/core/error.hpp>
#include <navee/core/file_io.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace navee {
namespace {

template <class Buffer>
Buffer read_all(const std::filesystem::path& path, uint64_t max_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail("{}: cannot read: {}", path.string(), ec.message());
  if (size > max_bytes) fail("{}: {} bytes is more than the {} bytes this file may have", path.string(), size, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open: {}", path.string(), std::strerror(errno));
  Buffer out(size_t(size), 0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(out.data()), std::streamsize(size)))
    fail("{}: read {} of {} bytes", path.string(), in.gcount(), size);
  return out;
}

}  // namespace

std::vector<uint8_t> read_binary_file(const std::filesystem::path& path, uint64_t max_bytes) {
  return read_all<std::vector<uint8_t>>(path, max_bytes);
}

std::string read_text_file(const std::filesystem::path& path, uint64_t max_bytes) {
  return read_all<std::string>(path, max_bytes);
}

}  // namespace navee
