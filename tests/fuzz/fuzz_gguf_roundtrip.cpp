// libFuzzer target: whatever the reader accepts, the writer writes again and the reader reads back with
// identical metadata (order, types, bit-exact values) and identical tensor infos and bytes. This checks
// that reader and writer agree on the format, on inputs far stranger than the hand-written tests.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <type_traits>

namespace {

using navee::gguf::Array;
using navee::gguf::Reader;
using navee::gguf::Value;

// Floats compare by bits, so that NaNs and signed zeros must survive unchanged too.
bool same(const Value& a, const Value& b) {
  if (a.data.index() != b.data.index()) return false;
  return std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        const T& y = std::get<T>(b.data);
        if constexpr (std::is_same_v<T, Array>) {
          if (x.element_type != y.element_type || x.items.size() != y.items.size()) return false;
          for (size_t i = 0; i < x.items.size(); ++i)
            if (!same(x.items[i], y.items[i])) return false;
          return true;
        } else if constexpr (std::is_floating_point_v<T>) {
          return std::memcmp(&x, &y, sizeof(T)) == 0;
        } else {
          return x == y;
        }
      },
      a.data);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::shared_ptr<const Reader> first;
  try {
    first = Reader::from_bytes({reinterpret_cast<const std::byte*>(data), size}, "fuzz.gguf");
  } catch (const navee::Error&) {
    return 0;  // not a valid file: nothing to round-trip
  }
  navee::gguf::Writer w;
  for (const auto& [key, value] : first->metadata()) w.set(key, value);
  for (const auto& t : first->tensors()) w.add_tensor(t.name, t.ne, t.type, first->tensor_data(t));
  const auto bytes = w.to_bytes();  // a valid file must be writable: an exception here is a finding
  const auto second = Reader::from_bytes(bytes, "rewritten.gguf");

  if (second->metadata().size() != first->metadata().size()) std::abort();
  for (size_t i = 0; i < first->metadata().size(); ++i) {
    if (first->metadata()[i].first != second->metadata()[i].first) std::abort();
    if (!same(first->metadata()[i].second, second->metadata()[i].second)) std::abort();
  }
  if (second->alignment() != first->alignment() || second->tensors().size() != first->tensors().size()) std::abort();
  for (size_t i = 0; i < first->tensors().size(); ++i) {
    const auto& a = first->tensors()[i];
    const auto& b = second->tensors()[i];
    if (a.name != b.name || a.ne != b.ne || a.type != b.type || a.nbytes != b.nbytes) std::abort();
    const auto da = first->tensor_data(a);
    const auto db = second->tensor_data(b);
    if (!std::equal(da.begin(), da.end(), db.begin(), db.end())) std::abort();
  }
  return 0;
}
