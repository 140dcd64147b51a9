// The fixture files were quantized from tiny-llama-f32.gguf by ggml's reference quantizers (no importance
// matrix). Re-quantizing the f32 tensors must give the same bytes, tensor by tensor, for every tensor
// whose type in the quantized file is the one under test.

#include <navee/core/dtype.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>

#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace navee {
namespace {

struct Case {
  const char* file;
  DType type;
};

// Returns the number of tensors of `type` compared (each asserted byte-equal).
int compare_tensors(const gguf::Reader& f32, const gguf::Reader& quantized, DType type) {
  int compared = 0;
  for (const gguf::TensorInfo& q : quantized.tensors()) {
    if (q.type != type) continue;
    SCOPED_TRACE(q.name);
    const gguf::TensorInfo& source = f32.require_tensor(q.name);
    EXPECT_EQ(source.type, DType::F32);
    EXPECT_EQ(source.ne, q.ne);
    if (source.type != DType::F32 || source.ne != q.ne) continue;

    const auto src = f32.tensor_data(source);
    const auto expected = quantized.tensor_data(q);
    const size_t row_bytes = dtype_row_bytes(type, q.ne[0]);
    std::vector<float> row(static_cast<size_t>(q.ne[0]));
    std::vector<std::byte> out(row_bytes);
    int64_t bad_rows = 0;
    int64_t first_bad = -1;
    for (int64_t r = 0; r < q.rows(); ++r) {
      std::memcpy(row.data(), src.data() + static_cast<size_t>(r * q.ne[0]) * sizeof(float),
                  row.size() * sizeof(float));
      EXPECT_TRUE(quantize_row(type, row.data(), out.data(), q.ne[0]));
      if (std::memcmp(out.data(), expected.data() + static_cast<size_t>(r) * row_bytes, row_bytes) != 0) {
        if (first_bad < 0) first_bad = r;
        ++bad_rows;
      }
    }
    EXPECT_EQ(bad_rows, 0) << dtype_name(type) << " " << q.name << ": " << bad_rows << " of " << q.rows()
                           << " rows differ, first " << first_bad;
    ++compared;
  }
  return compared;
}

class QuantizeReproduction : public ::testing::TestWithParam<Case> {};

TEST_P(QuantizeReproduction, MatchesTheFixtureBytes) {
  const Case c = GetParam();
  const std::string dir = "fixtures/models/";
  NAVEE_REQUIRE_SHARED(dir + "tiny-llama-f32.gguf");
  NAVEE_REQUIRE_SHARED(dir + c.file);
  const auto f32 = gguf::Reader::open(test::shared_path(dir + "tiny-llama-f32.gguf"));
  const auto quantized = gguf::Reader::open(test::shared_path(dir + c.file));
  EXPECT_GT(compare_tensors(*f32, *quantized, c.type), 0) << c.file << " holds no " << dtype_name(c.type);
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, QuantizeReproduction,
    ::testing::Values(Case{"tiny-llama-q8_0.gguf", DType::Q8_0}, Case{"tiny-llama-q4_0.gguf", DType::Q4_0},
                      Case{"tiny-llama-q4_0.gguf", DType::Q6_K}, Case{"tiny-llama-q4_1.gguf", DType::Q4_1},
                      Case{"tiny-llama-q5_0.gguf", DType::Q5_0}, Case{"tiny-llama-q5_1.gguf", DType::Q5_1},
                      Case{"tiny-llama-q4_k_m.gguf", DType::Q4_K}, Case{"tiny-llama-q4_k_m.gguf", DType::Q6_K},
                      Case{"tiny-llama-q5_k_m.gguf", DType::Q5_K}, Case{"tiny-llama-q6_k.gguf", DType::Q6_K},
                      Case{"tiny-llama-q3_k_m.gguf", DType::Q3_K}, Case{"tiny-llama-q2_k.gguf", DType::Q2_K},
                      Case{"tiny-llama-f16.gguf", DType::F16}, Case{"tiny-llama-bf16.gguf", DType::BF16}),
    [](const auto& info) {
      std::string name = std::string(info.param.file).substr(11);
      name = name.substr(0, name.size() - 5) + "_" + std::string(dtype_name(info.param.type));
      for (auto& ch : name)
        if (ch == '.' || ch == '-') ch = '_';
      return name;
    });

}  // namespace
}  // namespace navee
