// The ggml type table: ids, names and block geometry exactly as ggml.c's type_traits define them, so that
// every GGUF file's tensor types can be described (and refused by name) even where navee cannot compute.

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>

#include <array>
#include <cctype>

namespace navee {
namespace {

// One row per ggml id; ids that ggml removed (4, 5, 31-33, 36-38) have an empty name.
struct TypeRow {
  std::string_view name;
  int64_t block_elems;
  size_t block_bytes;
  bool weight_supported;
};

constexpr std::array<TypeRow, 40> kTypes = {{
    {"f32", 1, 4, true},          // 0
    {"f16", 1, 2, true},          // 1
    {"q4_0", 32, 18, true},       // 2
    {"q4_1", 32, 20, true},       // 3
    {"", 0, 0, false},            // 4  (Q4_2, removed)
    {"", 0, 0, false},            // 5  (Q4_3, removed)
    {"q5_0", 32, 22, true},       // 6
    {"q5_1", 32, 24, true},       // 7
    {"q8_0", 32, 34, true},       // 8
    {"q8_1", 32, 36, false},      // 9  activation format of the matmul kernels
    {"q2_K", 256, 84, true},      // 10
    {"q3_K", 256, 110, true},     // 11
    {"q4_K", 256, 144, true},     // 12
    {"q5_K", 256, 176, true},     // 13
    {"q6_K", 256, 210, true},     // 14
    {"q8_K", 256, 292, false},    // 15 activation format of the K-quant kernels
    {"iq2_xxs", 256, 66, false},  // 16
    {"iq2_xs", 256, 74, false},   // 17
    {"iq3_xxs", 256, 98, false},  // 18
    {"iq1_s", 256, 50, false},    // 19
    {"iq4_nl", 32, 18, false},    // 20
    {"iq3_s", 256, 110, false},   // 21
    {"iq2_s", 256, 82, false},    // 22
    {"iq4_xs", 256, 136, false},  // 23
    {"i8", 1, 1, false},          // 24
    {"i16", 1, 2, false},         // 25
    {"i32", 1, 4, false},         // 26
    {"i64", 1, 8, false},         // 27
    {"f64", 1, 8, false},         // 28
    {"iq1_m", 256, 56, false},    // 29
    {"bf16", 1, 2, true},         // 30
    {"", 0, 0, false},            // 31 (Q4_0_4_4, removed)
    {"", 0, 0, false},            // 32 (Q4_0_4_8, removed)
    {"", 0, 0, false},            // 33 (Q4_0_8_8, removed)
    {"tq1_0", 256, 54, false},    // 34
    {"tq2_0", 256, 66, false},    // 35
    {"", 0, 0, false},            // 36 (IQ4_NL_4_4, removed)
    {"", 0, 0, false},            // 37 (IQ4_NL_4_8, removed)
    {"", 0, 0, false},            // 38 (IQ4_NL_8_8, removed)
    {"mxfp4", 32, 17, false},     // 39
}};

constexpr DTypeInfo make_info(uint32_t id) {
  const TypeRow& r = kTypes[id];
  return DTypeInfo{static_cast<DType>(id), r.name, r.block_elems, r.block_bytes, r.weight_supported};
}

// Built once at compile time so that dtype_info(DType) can hand out references without a global object
// that needs construction.
constexpr std::array<DTypeInfo, 40> kInfos = [] {
  std::array<DTypeInfo, 40> infos{};
  for (uint32_t id = 0; id < infos.size(); ++id) infos[id] = make_info(id);
  return infos;
}();

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

}  // namespace

std::optional<DTypeInfo> dtype_info(uint32_t ggml_type_id) {
  if (ggml_type_id >= kInfos.size() || kInfos[ggml_type_id].name.empty()) return std::nullopt;
  return kInfos[ggml_type_id];
}

const DTypeInfo& dtype_info(DType type) {
  // Any id ggml defines is accepted (a DType may carry an IQ*/TQ* id read from a file), so that code
  // describing a refused tensor can still name it and size it.
  const auto id = static_cast<uint32_t>(type);
  if (id >= kInfos.size() || kInfos[id].name.empty()) fail("dtype_info: {} is not a ggml type id", id);
  return kInfos[id];
}

std::string_view dtype_name(DType type) { return dtype_info(type).name; }

std::optional<DType> dtype_from_name(std::string_view name) {
  for (uint32_t id = 0; id < kInfos.size(); ++id) {
    if (!kInfos[id].name.empty() && iequals(kInfos[id].name, name)) return static_cast<DType>(id);
  }
  return std::nullopt;
}

size_t dtype_row_bytes(DType type, int64_t n) {
  const DTypeInfo& info = dtype_info(type);
  if (n < 0 || n % info.block_elems != 0)
    fail("dtype_row_bytes: {} elements is not a multiple of {}'s block of {}", n, info.name, info.block_elems);
  return static_cast<size_t>(n / info.block_elems) * info.block_bytes;
}

}  // namespace navee
