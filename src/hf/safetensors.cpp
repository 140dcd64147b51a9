// SafetensorsFile: the header of one .safetensors file, validated against the file before any tensor is
// handed out. Tensor bytes stay in the read-only map (nothing is copied at open).

#include <navee/hf/safetensors.hpp>

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/core/mapped_file.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <limits>
#include <set>

namespace navee::hf {
namespace {

using nlohmann::json;

constexpr int kMaxRank = 8;

std::optional<StDType> parse_dtype(std::string_view s) {
  if (s == "BF16") return StDType::BF16;
  if (s == "F16") return StDType::F16;
  if (s == "F32") return StDType::F32;
  return std::nullopt;
}

uint64_t read_u64_le(std::span<const std::byte> b) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<uint64_t>(b[static_cast<size_t>(i)]);
  return v;
}

// The offsets array [begin, end] of one tensor, as unsigned integers.
std::pair<uint64_t, uint64_t> read_offsets(const json& entry, const std::string& file, const std::string& name) {
  const auto it = entry.find("data_offsets");
  if (it == entry.end()) fail("{}: tensor '{}' has no 'data_offsets'", file, name);
  if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number_unsigned() || !(*it)[1].is_number_unsigned()) {
    fail("{}: tensor '{}': 'data_offsets' is {}, expected [begin, end] of two non-negative integers", file, name,
         it->dump().substr(0, 80));
  }
  const uint64_t begin = (*it)[0].get<uint64_t>();
  const uint64_t end = (*it)[1].get<uint64_t>();
  if (end < begin) fail("{}: tensor '{}': 'data_offsets' end {} is before begin {}", file, name, end, begin);
  return {begin, end};
}

std::vector<int64_t> read_shape(const json& entry, const std::string& file, const std::string& name) {
  const auto it = entry.find("shape");
  if (it == entry.end()) fail("{}: tensor '{}' has no 'shape'", file, name);
  if (!it->is_array()) fail("{}: tensor '{}': 'shape' is {}, expected an array of integers", file, name, it->type_name());
  if (it->size() > static_cast<size_t>(kMaxRank))
    fail("{}: tensor '{}' has {} dimensions, more than {} are not supported", file, name, it->size(), kMaxRank);
  std::vector<int64_t> shape;
  for (const json& d : *it) {
    if (!d.is_number_unsigned() || d.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
      fail("{}: tensor '{}': shape entry {} is not a non-negative integer", file, name, d.dump().substr(0, 40));
    shape.push_back(static_cast<int64_t>(d.get<uint64_t>()));
  }
  return shape;
}

// Product of the dimensions times the element size, or an error when it overflows.
uint64_t byte_size(const std::vector<int64_t>& shape, StDType dtype, const std::string& file, const std::string& name) {
  uint64_t n = st_dtype_bytes(dtype);
  for (const int64_t d : shape) {
    const auto ud = static_cast<uint64_t>(d);
    if (ud != 0 && n > std::numeric_limits<uint64_t>::max() / ud)
      fail("{}: tensor '{}': shape {} overflows a 64-bit byte count", file, name, json(shape).dump());
    n *= ud;
  }
  return n;
}

}  // namespace

std::string_view st_dtype_name(StDType t) {
  switch (t) {
    case StDType::BF16: return "BF16";
    case StDType::F16: return "F16";
    case StDType::F32: return "F32";
  }
  return "?";
}

size_t st_dtype_bytes(StDType t) { return t == StDType::F32 ? 4 : 2; }

int64_t StTensor::n_elements() const {
  int64_t n = 1;
  for (const int64_t d : shape) n *= d;  // validated at open: the byte size fits in 64 bits
  return n;
}

std::string StTensor::shape_string() const { return fmt::format("[{}]", fmt::join(shape, ", ")); }

void StTensor::to_f32(std::span<float> dst) const {
  const auto n = static_cast<size_t>(n_elements());
  if (dst.size() != n) fail("{}: tensor '{}': {} floats requested, it has {}", *file, name, dst.size(), n);
  if (n == 0) return;  // memcpy from/to the null pointers of empty spans is undefined
  const std::byte* p = data.data();
  switch (dtype) {
    case StDType::F32:
      std::memcpy(dst.data(), p, n * 4);
      return;
    case StDType::BF16:
    case StDType::F16:
      for (size_t i = 0; i < n; ++i) {
        uint16_t h = 0;
        std::memcpy(&h, p + 2 * i, 2);  // data need not be 2-byte aligned
        dst[i] = dtype == StDType::BF16 ? bf16_to_f32(h) : f16_to_f32(h);
      }
      return;
  }
}

std::vector<float> StTensor::to_f32() const {
  std::vector<float> out(static_cast<size_t>(n_elements()));
  to_f32(out);
  return out;
}

SafetensorsFile::~SafetensorsFile() = default;

std::shared_ptr<const SafetensorsFile> SafetensorsFile::open(const std::filesystem::path& path) {
  std::shared_ptr<SafetensorsFile> f(new SafetensorsFile());
  f->name_ = path.string();
  f->map_ = std::make_unique<MappedFile>(path);
  f->bytes_ = f->map_->bytes();
  f->parse();
  return f;
}

std::shared_ptr<const SafetensorsFile> SafetensorsFile::from_bytes(std::span<const std::byte> bytes,
                                                                   std::string display_name) {
  std::shared_ptr<SafetensorsFile> f(new SafetensorsFile());
  f->name_ = std::move(display_name);
  f->bytes_ = bytes;
  f->parse();
  return f;
}

const StTensor* SafetensorsFile::find(std::string_view name) const {
  const auto it = index_.find(std::string(name));
  return it == index_.end() ? nullptr : &tensors_[it->second];
}

void SafetensorsFile::parse() {
  if (bytes_.size() < 8) fail("{}: {} bytes, too short for a safetensors file (8-byte header length first)", name_, bytes_.size());
  const uint64_t header_len = read_u64_le(bytes_.first(8));
  if (header_len > kMaxHeaderBytes)
    fail("{}: header length {} is above the safetensors limit of {} bytes", name_, header_len, kMaxHeaderBytes);
  if (header_len > bytes_.size() - 8)
    fail("{}: header length {} runs past the end of the file ({} bytes)", name_, header_len, bytes_.size());
  if (header_len < 2) fail("{}: header length {} is too short for a JSON object", name_, header_len);
  const auto* text = reinterpret_cast<const char*>(bytes_.data() + 8);
  if (text[0] != '{') fail("{}: header does not start with '{{' (not a safetensors JSON header)", name_);

  // nlohmann keeps the last of duplicate keys silently; a tensor named twice is a corrupt header.
  std::set<std::string> seen;
  std::string duplicate;
  const auto on_event = [&](int depth, json::parse_event_t event, json& parsed) {
    if (depth == 1 && event == json::parse_event_t::key && duplicate.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!seen.insert(key).second) duplicate = key;
    }
    return true;
  };
  json header;
  try {
    header = json::parse(text, text + header_len, on_event);
  } catch (const json::exception& e) {
    fail("{}: header is not valid JSON: {}", name_, e.what());
  }
  if (!duplicate.empty()) fail("{}: header names '{}' twice", name_, duplicate);
  if (!header.is_object()) fail("{}: header is a JSON {}, expected an object", name_, header.type_name());

  const std::span<const std::byte> buffer = bytes_.subspan(8 + header_len);
  struct Extent {
    uint64_t begin, end;
    size_t tensor;
  };
  std::vector<Extent> extents;
  for (const auto& [key, entry] : header.items()) {
    if (key == "__metadata__") {
      if (!entry.is_object()) fail("{}: '__metadata__' is a JSON {}, expected an object of strings", name_, entry.type_name());
      for (const auto& [mk, mv] : entry.items()) {
        if (!mv.is_string()) fail("{}: '__metadata__' entry '{}' is a JSON {}, expected a string", name_, mk, mv.type_name());
        metadata_[mk] = mv.get<std::string>();
      }
      continue;
    }
    if (!entry.is_object()) fail("{}: tensor '{}' is a JSON {}, expected an object", name_, key, entry.type_name());
    StTensor t;
    t.name = key;
    const auto dt = entry.find("dtype");
    if (dt == entry.end() || !dt->is_string()) fail("{}: tensor '{}' has no 'dtype' string", name_, key);
    const auto dtype = parse_dtype(dt->get<std::string>());
    if (!dtype)
      fail("{}: tensor '{}' has dtype '{}', navee reads only BF16, F16 and F32", name_, key, dt->get<std::string>());
    t.dtype = *dtype;
    t.shape = read_shape(entry, name_, key);
    const auto [begin, end] = read_offsets(entry, name_, key);
    const uint64_t nbytes = byte_size(t.shape, t.dtype, name_, key);
    if (end - begin != nbytes)
      fail("{}: tensor '{}': data_offsets [{}, {}] hold {} bytes, but {} {} needs {}", name_, key, begin, end,
           end - begin, st_dtype_name(t.dtype), t.shape_string(), nbytes);
    if (end > buffer.size())
      fail("{}: tensor '{}': data_offsets end {} is past the data buffer ({} bytes)", name_, key, end, buffer.size());
    t.data = buffer.subspan(static_cast<size_t>(begin), static_cast<size_t>(nbytes));
    t.file = &name_;
    extents.push_back({begin, end, tensors_.size()});
    tensors_.push_back(std::move(t));
  }

  // The reference implementation requires the tensors to tile the buffer exactly, in offset order.
  std::sort(extents.begin(), extents.end(), [](const Extent& a, const Extent& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  uint64_t at = 0;
  for (const Extent& e : extents) {
    if (e.begin != at) {
      fail("{}: tensor '{}' starts at data offset {}, expected {} ({} the previous tensor)", name_,
           tensors_[e.tensor].name, e.begin, at, e.begin < at ? "overlapping" : "a gap after");
    }
    at = e.end;
  }
  if (at != buffer.size())
    fail("{}: the tensors cover {} bytes of the {}-byte data buffer (trailing bytes are not allowed)", name_, at,
         buffer.size());

  for (size_t i = 0; i < tensors_.size(); ++i) index_.emplace(tensors_[i].name, i);
}

}  // namespace navee::hf
