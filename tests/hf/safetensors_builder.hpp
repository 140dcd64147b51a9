#pragma once
// Builds safetensors images for the hf tests: well-formed ones from tensors, and any header text for the
// malformed cases. Written from the format's definition (u64 LE header length, JSON, data buffer).

#include <navee/core/dtype.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace navee::test {

struct StEntry {
  std::string name;
  std::string dtype;  // "BF16", "F16", "F32" (or anything, for malformed cases)
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;
};

// Raw image: the 8-byte length of `header` then `header` then `data`.
inline std::vector<std::byte> st_image(const std::string& header, const std::vector<uint8_t>& data) {
  std::vector<std::byte> out(8 + header.size() + data.size());
  const uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<std::byte>((n >> (8 * i)) & 0xff);
  std::memcpy(out.data() + 8, header.data(), header.size());
  if (!data.empty()) std::memcpy(out.data() + 8 + header.size(), data.data(), data.size());
  return out;
}

// A valid file of these tensors, data in entry order.
inline std::vector<std::byte> st_build(const std::vector<StEntry>& entries, const nlohmann::json& metadata = nullptr) {
  nlohmann::json header = nlohmann::json::object();
  std::vector<uint8_t> data;
  for (const StEntry& e : entries) {
    header[e.name] = {{"dtype", e.dtype}, {"shape", e.shape}, {"data_offsets", {data.size(), data.size() + e.bytes.size()}}};
    data.insert(data.end(), e.bytes.begin(), e.bytes.end());
  }
  if (!metadata.is_null()) header["__metadata__"] = metadata;
  return st_image(header.dump(), data);
}

inline std::vector<uint8_t> bf16_bytes(const std::vector<float>& values) {
  std::vector<uint8_t> out;
  for (const float v : values) {
    const uint16_t h = f32_to_bf16(v);
    out.push_back(static_cast<uint8_t>(h & 0xff));
    out.push_back(static_cast<uint8_t>(h >> 8));
  }
  return out;
}

inline std::vector<uint8_t> f32_bytes(const std::vector<float>& values) {
  std::vector<uint8_t> out(values.size() * 4);
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

inline void write_bytes(const std::filesystem::path& path, const std::vector<std::byte>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
}

}  // namespace navee::test
