// libFuzzer target: the safetensors header parser on arbitrary bytes. A navee::Error is the only
// acceptable failure; any crash, sanitizer report, hang or other exception is a bug. When the parser
// accepts an image, every tensor's span must lie inside the input and be read in full (as float), so that
// a bounds mistake in validation shows up here as an ASan report rather than in `navee convert`.

#include <navee/core/error.hpp>
#include <navee/hf/safetensors.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  try {
    const auto f = navee::hf::SafetensorsFile::from_bytes(bytes, "fuzz.safetensors");
    double h = 0;
    size_t total = 0;
    for (const auto& t : f->tensors()) {
      if (f->find(t.name) != &t) std::abort();
      if (t.data.size() != static_cast<size_t>(t.n_elements()) * navee::hf::st_dtype_bytes(t.dtype)) std::abort();
      if (t.data.size() > 0 &&
          (t.data.data() < bytes.data() || t.data.data() + t.data.size() > bytes.data() + bytes.size()))
        std::abort();
      total += t.data.size();
      for (const float v : t.to_f32()) h += static_cast<double>(v == v ? 1 : 0);
      h += static_cast<double>(t.shape_string().size());
    }
    if (total > size) std::abort();  // the tensors tile the data buffer, which lies inside the input
    for (const auto& [k, v] : f->metadata()) h += static_cast<double>(k.size() + v.size());
    volatile double sink = h;  // keeps the reads from being optimized away
    (void)sink;
  } catch (const navee::Error&) {
    // Refusing the input with a message is the expected outcome for almost every input.
  }
  return 0;
}
