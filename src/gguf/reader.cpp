// Opening a GGUF file and looking things up in it; the parsing itself is in reader_parse.cpp.

#include <navee/core/error.hpp>
#include <navee/core/mapped_file.hpp>
#include <navee/gguf/reader.hpp>

namespace navee::gguf {

int64_t TensorInfo::n_elements() const {
  int64_t n = 1;
  for (int64_t d : ne) n *= d;  // the reader has checked that this cannot overflow
  return n;
}

int64_t TensorInfo::rows() const {
  int64_t n = 1;
  for (size_t i = 1; i < ne.size(); ++i) n *= ne[i];
  return n;
}

std::string TensorInfo::shape_string() const {
  std::string s = "[";
  for (size_t i = 0; i < ne.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", ne[i]);
  return s + "]";
}

std::shared_ptr<const Reader> Reader::open(const std::filesystem::path& path, const ReadLimits& limits) {
  std::shared_ptr<Reader> r(new Reader());
  r->name_ = path.string();
  r->map_ = std::make_unique<MappedFile>(path);
  r->bytes_ = r->map_->bytes();
  r->parse(limits);
  return r;
}

std::shared_ptr<const Reader> Reader::from_bytes(std::span<const std::byte> bytes, std::string display_name,
                                                 const ReadLimits& limits) {
  std::shared_ptr<Reader> r(new Reader());
  r->name_ = std::move(display_name);
  r->bytes_ = bytes;
  r->parse(limits);
  return r;
}

Reader::~Reader() = default;

const Value* Reader::find(std::string_view key) const {
  const auto it = metadata_index_.find(std::string(key));
  return it == metadata_index_.end() ? nullptr : &metadata_[it->second].second;
}

namespace {

[[noreturn]] void wrong_type(const std::string& file, std::string_view key, const Value& v, std::string_view expected) {
  fail("{}: metadata key '{}': type {}, expected {}", file, key, value_type_name(v.type()), expected);
}

[[noreturn]] void missing(const std::string& file, std::string_view key, std::string_view expected) {
  fail("{}: metadata key '{}' is missing (expected {})", file, key, expected);
}

}  // namespace

std::optional<int64_t> Reader::get_int(std::string_view key) const {
  const Value* v = find(key);
  if (v == nullptr) return std::nullopt;
  if (const auto i = v->as_int()) return i;  // like Value::as_int, a bool reads as 0 or 1
  if (v->type() == ValueType::UINT64)
    fail("{}: metadata key '{}': u64 value {} does not fit in int64", name_, key, std::get<uint64_t>(v->data));
  wrong_type(name_, key, *v, "an integer");
}

std::optional<double> Reader::get_float(std::string_view key) const {
  const Value* v = find(key);
  if (v == nullptr) return std::nullopt;
  if (const auto f = v->as_float()) return f;
  wrong_type(name_, key, *v, "a number");
}

std::optional<bool> Reader::get_bool(std::string_view key) const {
  const Value* v = find(key);
  if (v == nullptr) return std::nullopt;
  if (const auto b = v->as_bool()) return b;
  wrong_type(name_, key, *v, "bool");
}

std::optional<std::string> Reader::get_string(std::string_view key) const {
  const Value* v = find(key);
  if (v == nullptr) return std::nullopt;
  if (const auto* s = v->as_string()) return *s;
  wrong_type(name_, key, *v, "string");
}

const Array* Reader::get_array(std::string_view key) const {
  const Value* v = find(key);
  if (v == nullptr) return nullptr;
  if (const auto* a = v->as_array()) return a;
  wrong_type(name_, key, *v, "array");
}

int64_t Reader::require_int(std::string_view key) const {
  if (const auto i = get_int(key)) return *i;
  missing(name_, key, "an integer");
}

double Reader::require_float(std::string_view key) const {
  if (const auto f = get_float(key)) return *f;
  missing(name_, key, "a number");
}

std::string Reader::require_string(std::string_view key) const {
  if (auto s = get_string(key)) return std::move(*s);
  missing(name_, key, "string");
}

const Array& Reader::require_array(std::string_view key) const {
  if (const Array* a = get_array(key)) return *a;
  missing(name_, key, "array");
}

const TensorInfo* Reader::find_tensor(std::string_view name) const {
  const auto it = tensor_index_.find(std::string(name));
  return it == tensor_index_.end() ? nullptr : &tensors_[it->second];
}

const TensorInfo& Reader::require_tensor(std::string_view name) const {
  if (const TensorInfo* t = find_tensor(name)) return *t;
  fail("{}: tensor '{}' not found ({} tensors in the file)", name_, name, tensors_.size());
}

std::span<const std::byte> Reader::tensor_data(const TensorInfo& t) const {
  // parse() validated every tensor of this file; this guards against a TensorInfo from elsewhere.
  const uint64_t size = bytes_.size();
  if (data_offset_ > size || t.offset > size - data_offset_ || t.nbytes > size - data_offset_ - t.offset)
    fail("{}: tensor '{}': data [{}, {}) lies outside the file", name_, t.name, t.offset, t.offset + t.nbytes);
  return bytes_.subspan(static_cast<size_t>(data_offset_ + t.offset), t.nbytes);
}

}  // namespace navee::gguf
