// Parsing and validation of a GGUF image (header, metadata, tensor infos, data layout). Every count is
// compared with the bytes that remain before anything is allocated for it, so a hostile file cannot make
// the reader allocate more than a small multiple of its own size.

#include "cursor.hpp"
#include "shared_rules.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>

#include <algorithm>
#include <limits>
#include <numeric>

namespace navee::gguf {

namespace {

using detail::Cursor;
using detail::fail_at;

// Smallest possible encodings, used to refuse counts that the rest of the file cannot hold.
constexpr uint64_t kMinKvBytes = 8 + 4 + 1;              // empty key, type, one-byte value
constexpr uint64_t kMinTensorInfoBytes = 8 + 4 + 8 + 4 + 8;  // empty name, n_dims, one ne, type, offset
constexpr uint32_t kLastValueType = static_cast<uint32_t>(ValueType::FLOAT64);

uint64_t min_encoded_bytes(ValueType t) {
  switch (t) {
    case ValueType::UINT8:
    case ValueType::INT8:
    case ValueType::BOOL: return 1;
    case ValueType::UINT16:
    case ValueType::INT16: return 2;
    case ValueType::UINT32:
    case ValueType::INT32:
    case ValueType::FLOAT32: return 4;
    case ValueType::UINT64:
    case ValueType::INT64:
    case ValueType::FLOAT64:
    case ValueType::STRING: return 8;  // a string is at least its length field
    case ValueType::ARRAY: return 4 + 8;
  }
  return 1;
}

std::string magic_text(uint32_t magic) {
  std::string text;
  std::string hex;
  for (int i = 0; i < 4; ++i) {
    const auto c = static_cast<unsigned char>(magic >> (8 * i));
    text += (c >= 0x20 && c < 0x7F) ? static_cast<char>(c) : '.';
    hex += fmt::format("{}{:02x}", i ? " " : "", c);
  }
  return fmt::format("'{}' ({})", text, hex);
}

// Reads one metadata value; keeps the key and the item path for error messages.
class ValueParser {
 public:
  // `items_left` is the budget of array items for the whole file; arrays of this value draw from it.
  ValueParser(Cursor& cur, const ReadLimits& limits, std::string_view key, uint64_t& items_left)
      : cur_(cur), limits_(limits), key_(key), items_left_(items_left) {}

  std::string field() const {
    std::string f = fmt::format("metadata key '{}'", detail::shown(key_));
    for (uint64_t i : path_) f += fmt::format(" item {}", i);
    return f;
  }

  ValueType read_type() {
    const size_t at = cur_.offset();
    const auto id = cur_.scalar<uint32_t>([&] { return field() + " type"; });
    if (id > kLastValueType)
      fail_at(cur_.file(), field(), fmt::format("unknown value type {}, expected 0..{}", id, kLastValueType), at);
    return static_cast<ValueType>(id);
  }

  // `depth` is the number of arrays that enclose this value.
  Value read(ValueType t, int depth) {
    const auto what = [&] { return field(); };
    switch (t) {
      case ValueType::UINT8: return Value{cur_.scalar<uint8_t>(what)};
      case ValueType::INT8: return Value{cur_.scalar<int8_t>(what)};
      case ValueType::UINT16: return Value{cur_.scalar<uint16_t>(what)};
      case ValueType::INT16: return Value{cur_.scalar<int16_t>(what)};
      case ValueType::UINT32: return Value{cur_.scalar<uint32_t>(what)};
      case ValueType::INT32: return Value{cur_.scalar<int32_t>(what)};
      case ValueType::FLOAT32: return Value{cur_.scalar<float>(what)};
      case ValueType::UINT64: return Value{cur_.scalar<uint64_t>(what)};
      case ValueType::INT64: return Value{cur_.scalar<int64_t>(what)};
      case ValueType::FLOAT64: return Value{cur_.scalar<double>(what)};
      case ValueType::STRING: return Value{cur_.string(limits_.max_string_bytes, what)};
      case ValueType::BOOL: {
        const size_t at = cur_.offset();
        const auto b = cur_.scalar<uint8_t>(what);
        if (b > 1) fail_at(cur_.file(), field(), fmt::format("bool value {}, expected 0 or 1", b), at);
        return Value{b == 1};
      }
      case ValueType::ARRAY: return Value{read_array(depth + 1)};
    }
    fail_at(cur_.file(), field(), "unknown value type", cur_.offset());
  }

 private:
  Array read_array(int level) {
    const size_t at = cur_.offset();
    if (level > limits_.max_array_depth)
      fail_at(cur_.file(), field(),
              fmt::format("arrays nested {} deep, more than the limit of {}", level, limits_.max_array_depth), at);
    Array a;
    a.element_type = read_type();
    const size_t count_at = cur_.offset();
    const auto n = cur_.scalar<uint64_t>([&] { return field() + " item count"; });
    if (n > limits_.max_array_items)
      fail_at(cur_.file(), field(),
              fmt::format("array of {} items exceeds the limit of {} items", n, limits_.max_array_items), count_at);
    if (n > items_left_)
      fail_at(cur_.file(), field(),
              fmt::format("array of {} items exceeds what is left ({}) of the limit of {} array items per file", n,
                          items_left_, limits_.max_total_array_items),
              count_at);
    items_left_ -= n;
    const uint64_t each = min_encoded_bytes(a.element_type);
    if (n > cur_.remaining() / each)
      fail_at(cur_.file(), field(),
              fmt::format("array of {} {} items needs at least {} bytes each, but only {} bytes are left", n,
                          value_type_name(a.element_type), each, cur_.remaining()),
              count_at);
    a.items.reserve(static_cast<size_t>(n));
    path_.push_back(0);
    for (uint64_t i = 0; i < n; ++i) {
      path_.back() = i;
      a.items.push_back(read(a.element_type, level));
    }
    path_.pop_back();
    return a;
  }

  Cursor& cur_;
  const ReadLimits& limits_;
  std::string_view key_;
  uint64_t& items_left_;
  std::vector<uint64_t> path_;  // item indices of the enclosing arrays
};

// a * b, or nullopt when it does not fit.
std::optional<uint64_t> checked_mul(uint64_t a, uint64_t b) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a) return std::nullopt;
  return a * b;
}

}  // namespace

void Reader::parse(const ReadLimits& limits) {
  const std::string_view file = name_;
  Cursor cur(bytes_, file);

  // --- header ---
  const auto magic = cur.scalar<uint32_t>([] { return std::string("magic"); });
  if (magic != kMagic)
    fail_at(file, "magic", fmt::format("not a GGUF file: expected 'GGUF', found {}", magic_text(magic)), 0);
  const auto version = cur.scalar<uint32_t>([] { return std::string("version"); });
  if (version == 1)
    fail_at(file, "version",
            "GGUF version 1 is not supported (expected 2 or 3); convert the file again with a current llama.cpp", 4);
  // A big-endian file stores a small version number with its bytes reversed (ggml detects it the same way).
  const uint32_t swapped = __builtin_bswap32(version);
  if ((version & 0xFFFFu) == 0 && swapped >= 1 && swapped <= 3)
    fail_at(file, "version",
            fmt::format("found {} byte-swapped: the file is big-endian, only little-endian GGUF is supported",
                        swapped),
            4);
  if (version != 2 && version != 3)
    fail_at(file, "version", fmt::format("expected 2 or 3, found {}", version), 4);
  version_ = version;

  const auto n_tensors = cur.scalar<uint64_t>([] { return std::string("tensor count"); });
  const auto n_kv = cur.scalar<uint64_t>([] { return std::string("metadata count"); });
  const uint64_t left = cur.remaining();
  if (n_tensors > limits.max_tensors)
    fail_at(file, "tensor count", fmt::format("{} exceeds the limit of {}", n_tensors, limits.max_tensors), 8);
  if (n_tensors > left / kMinTensorInfoBytes)
    fail_at(file, "tensor count",
            fmt::format("{} tensors need at least {} bytes each, but only {} bytes follow the header", n_tensors,
                        kMinTensorInfoBytes, left),
            8);
  if (n_kv > limits.max_metadata)
    fail_at(file, "metadata count", fmt::format("{} exceeds the limit of {}", n_kv, limits.max_metadata), 16);
  if (n_kv > (left - n_tensors * kMinTensorInfoBytes) / kMinKvBytes)
    fail_at(file, "metadata count",
            fmt::format("{} entries need at least {} bytes each, but only {} bytes follow the header "
                        "(and the tensor infos)",
                        n_kv, kMinKvBytes, left - n_tensors * kMinTensorInfoBytes),
            16);

  // --- metadata ---
  metadata_.reserve(static_cast<size_t>(n_kv));
  uint64_t array_items_left = limits.max_total_array_items;
  for (uint64_t i = 0; i < n_kv; ++i) {
    const size_t key_at = cur.offset();
    auto key = cur.string(limits.max_string_bytes, [&] { return fmt::format("metadata entry #{} key", i); });
    if (key.empty()) fail_at(file, fmt::format("metadata entry #{} key", i), "empty key", key_at);
    if (metadata_index_.count(key) != 0)
      fail_at(file, fmt::format("metadata key '{}'", detail::shown(key)),
              fmt::format("duplicate key (first defined as entry #{})", metadata_index_.at(key)), key_at);
    ValueParser parser(cur, limits, key, array_items_left);
    const ValueType type = parser.read_type();
    const size_t value_at = cur.offset();
    Value value = parser.read(type, 0);
    if (key == "general.alignment") {
      const auto* a = std::get_if<uint32_t>(&value.data);
      if (a == nullptr)
        fail_at(file, parser.field(), fmt::format("type {}, expected u32", value_type_name(type)), value_at);
      if (*a == 0 || !std::has_single_bit(*a))
        fail_at(file, parser.field(), fmt::format("value {}, expected a non-zero power of two", *a), value_at);
      alignment_ = *a;
    }
    metadata_index_.emplace(key, metadata_.size());
    metadata_.emplace_back(std::move(key), std::move(value));
  }

  // --- tensor infos ---
  std::vector<size_t> info_at;  // where each tensor's info starts, for messages about its layout
  tensors_.reserve(static_cast<size_t>(n_tensors));
  info_at.reserve(static_cast<size_t>(n_tensors));
  for (uint64_t i = 0; i < n_tensors; ++i) {
    const size_t at = cur.offset();
    TensorInfo t;
    t.name = cur.string(limits.max_string_bytes, [&] { return fmt::format("tensor #{} name", i); });
    if (t.name.empty()) fail_at(file, fmt::format("tensor #{} name", i), "empty name", at);
    if (t.name.size() > detail::kMaxTensorNameBytes)
      fail_at(file, fmt::format("tensor #{} name '{}'", i, detail::shown(t.name)),
              fmt::format("{} bytes, longer than ggml's limit of {}", t.name.size(), detail::kMaxTensorNameBytes), at);
    const std::string field = fmt::format("tensor '{}'", detail::shown(t.name));
    const auto what = [&] { return field; };
    if (tensor_index_.count(t.name) != 0)
      fail_at(file, field, fmt::format("duplicate tensor name (first defined as tensor #{})", tensor_index_.at(t.name)),
              at);

    const size_t dims_at = cur.offset();
    const auto n_dims = cur.scalar<uint32_t>(what);
    if (n_dims < 1 || n_dims > static_cast<uint32_t>(kMaxDims))
      fail_at(file, field, fmt::format("n_dims is {}, expected 1..{}", n_dims, kMaxDims), dims_at);
    // The product of the non-zero dimensions must fit in int64 too, so that rows() and n_elements() can
    // never overflow, even for an empty tensor such as [0, 2^40, 2^40].
    int64_t nonzero_product = 1;
    bool empty = false;
    for (uint32_t d = 0; d < n_dims; ++d) {
      const size_t ne_at = cur.offset();
      const auto ne = cur.scalar<int64_t>(what);
      if (ne < 0) fail_at(file, field, fmt::format("ne[{}] is {}, expected >= 0", d, ne), ne_at);
      if (ne == 0) {
        empty = true;
      } else if (__builtin_mul_overflow(nonzero_product, ne, &nonzero_product)) {
        fail_at(file, field, fmt::format("ne[{}] = {} makes the element count overflow int64", d, ne), ne_at);
      }
      t.ne.push_back(ne);
    }
    const int64_t elements = empty ? 0 : nonzero_product;

    const size_t type_at = cur.offset();
    const auto type_id = cur.scalar<uint32_t>(what);
    const auto info = dtype_info(type_id);
    if (!info)
      fail_at(file, field, fmt::format("unknown type id {} (not a ggml type)", type_id), type_at);
    t.type = info->type;
    if (t.ne[0] % info->block_elems != 0)
      fail_at(file, field,
              fmt::format("ne[0] = {} is not a multiple of {}, the block size of {}", t.ne[0], info->block_elems,
                          info->name),
              dims_at);

    const size_t offset_at = cur.offset();
    t.offset = cur.scalar<uint64_t>(what);
    if (t.offset % alignment_ != 0)
      fail_at(file, field,
              fmt::format("data offset {} is not a multiple of the alignment {}", t.offset, alignment_), offset_at);

    const int64_t rows = t.ne[0] == 0 ? 0 : elements / t.ne[0];
    const auto row_bytes = checked_mul(static_cast<uint64_t>(t.ne[0] / info->block_elems), info->block_bytes);
    const auto nbytes = row_bytes ? checked_mul(*row_bytes, static_cast<uint64_t>(rows)) : std::nullopt;
    if (!nbytes || *nbytes > std::numeric_limits<size_t>::max())
      fail_at(file, field, fmt::format("{} {} does not fit in memory", info->name, detail::shape_text(t.ne)), dims_at);
    t.nbytes = static_cast<size_t>(*nbytes);

    tensor_index_.emplace(t.name, tensors_.size());
    tensors_.push_back(std::move(t));
    info_at.push_back(at);
  }

  // --- data section ---
  const uint64_t size = bytes_.size();
  const uint64_t end_of_infos = cur.offset();
  data_offset_ = (end_of_infos + alignment_ - 1) / alignment_ * alignment_;
  if (tensors_.empty()) return;
  if (data_offset_ > size)
    fail_at(file, "data section",
            fmt::format("starts at byte {} (after alignment to {}), past the end of the file ({} bytes)", data_offset_,
                        alignment_, size),
            end_of_infos);
  const uint64_t data_size = size - data_offset_;
  for (size_t i = 0; i < tensors_.size(); ++i) {
    const TensorInfo& t = tensors_[i];
    if (t.offset > data_size || t.nbytes > data_size - t.offset)
      fail_at(file, fmt::format("tensor '{}'", detail::shown(t.name)),
              fmt::format("data [{}, {}) of the data section (file bytes from {}) lies past the end of the file "
                          "({} data bytes)",
                          t.offset, t.offset + static_cast<uint64_t>(t.nbytes), data_offset_, data_size),
              info_at[i]);
  }
  // Tensors may come in any order, but two must never share bytes.
  std::vector<size_t> by_offset(tensors_.size());
  std::iota(by_offset.begin(), by_offset.end(), size_t{0});
  std::sort(by_offset.begin(), by_offset.end(),
            [&](size_t a, size_t b) { return tensors_[a].offset < tensors_[b].offset; });
  const TensorInfo* prev = nullptr;
  for (size_t idx : by_offset) {
    const TensorInfo& t = tensors_[idx];
    if (t.nbytes == 0) continue;
    if (prev != nullptr && t.offset < prev->offset + prev->nbytes)
      fail_at(file, fmt::format("tensor '{}'", detail::shown(t.name)),
              fmt::format("data [{}, {}) overlaps tensor '{}' at [{}, {})", t.offset, t.offset + t.nbytes,
                          detail::shown(prev->name), prev->offset, prev->offset + prev->nbytes),
              info_at[idx]);
    prev = &t;
  }
}

}  // namespace navee::gguf
