#include <navee/hf/safetensors_write.hpp>

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

namespace navee::hf {

void write_safetensors_bf16(const std::filesystem::path& path, const std::vector<StTensorToWrite>& tensors) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  header["__metadata__"] = {{"format", "pt"}};
  std::set<std::string> names;
  uint64_t offset = 0;
  for (const auto& t : tensors) {
    if (!names.insert(t.name).second) fail("{}: tensor '{}' written twice", path.string(), t.name);
    uint64_t n = 1;
    for (const int64_t d : t.shape) {
      if (d < 0) fail("{}: tensor '{}' has a negative dimension", path.string(), t.name);
      n *= static_cast<uint64_t>(d);
    }
    header[t.name] = {{"dtype", "BF16"}, {"shape", t.shape}, {"data_offsets", {offset, offset + 2 * n}}};
    offset += 2 * n;
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // the data starts 8-byte aligned
  if (text.size() > SafetensorsFile::kMaxHeaderBytes)
    fail("{}: header of {} bytes is over safetensors' limit", path.string(), text.size());

  const std::filesystem::path tmp = path.string() + ".tmp";
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("{}: cannot create", tmp.string());
    const uint64_t len = text.size();
    unsigned char le[8];
    for (int i = 0; i < 8; ++i) le[i] = static_cast<unsigned char>(len >> (8 * i));
    out.write(reinterpret_cast<const char*>(le), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    std::vector<float> values;
    std::vector<uint16_t> bf16;
    for (const auto& t : tensors) {
      int64_t n = 1;
      for (const int64_t d : t.shape) n *= d;
      values.assign(static_cast<size_t>(n), 0.0f);
      t.fill(values);
      bf16.resize(values.size());
      for (size_t i = 0; i < values.size(); ++i) bf16[i] = f32_to_bf16(values[i]);
      out.write(reinterpret_cast<const char*>(bf16.data()), static_cast<std::streamsize>(bf16.size() * 2));
      if (!out) fail("{}: write failed at tensor '{}' (disk full?)", tmp.string(), t.name);
    }
    out.close();
    if (!out) fail("{}: write failed (disk full?)", tmp.string());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);  // no partial file is left behind
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail("{}: cannot move the written file into place", path.string());
  }
}

}  // namespace navee::hf
