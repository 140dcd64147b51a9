// libFuzzer target: the GGUF reader on arbitrary bytes. A navee::Error is the only acceptable failure; any
// crash, sanitizer report, hang or other exception is a bug. When the reader accepts an image, every
// metadata value and every byte of every tensor is touched, so that a bounds mistake in validation shows up
// as an ASan report here rather than in a model load.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

namespace {

using navee::gguf::Array;
using navee::gguf::Reader;
using navee::gguf::Value;

size_t touch(const Value& v) {
  size_t h = static_cast<size_t>(v.type());
  h += v.as_int().value_or(0) != 0 ? 1 : 0;
  h += v.as_float().has_value() ? 1 : 0;
  h += v.as_bool().value_or(false) ? 1 : 0;
  if (const std::string* s = v.as_string()) h += s->size();
  if (const Array* a = v.as_array()) {
    for (const Value& item : a->items) {
      if (item.type() != a->element_type) std::abort();  // the reader must build homogeneous arrays
      h += touch(item);
    }
  }
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  try {
    const auto r = Reader::from_bytes(bytes, "fuzz.gguf");
    size_t h = 0;
    for (const auto& [key, value] : r->metadata()) {
      if (r->find(key) != &value) std::abort();
      h += touch(value) + value.to_display().size();
    }
    // The typed getters either answer or throw navee::Error for keys of any type.
    for (const auto& [key, value] : r->metadata()) {
      try {
        h += static_cast<size_t>(r->get_int(key).value_or(0));
      } catch (const navee::Error&) {
      }
      try {
        h += r->get_string(key).value_or("").size();
      } catch (const navee::Error&) {
      }
    }
    if (r->data_offset() % r->alignment() != 0) std::abort();
    for (const auto& t : r->tensors()) {
      if (r->find_tensor(t.name) != &t) std::abort();
      const auto span = r->tensor_data(t);
      if (span.size() != t.nbytes) std::abort();
      if (span.data() < bytes.data() || span.data() + span.size() > bytes.data() + bytes.size()) std::abort();
      for (std::byte b : span) h += static_cast<size_t>(b);
      h += static_cast<size_t>(t.n_elements() + t.rows()) + t.shape_string().size();
    }
    volatile size_t sink = h;  // keeps the reads from being optimized away
    (void)sink;
  } catch (const navee::Error&) {
    // Refusing the input with a message is the expected outcome for almost every input.
  }
  return 0;
}
