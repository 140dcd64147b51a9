// `navee quantize` end to end: the built binary re-quantizes tiny-llama-f32.gguf and must produce the
// fixture files' tensors (types and bytes), which llama.cpp's llama-quantize made from the same source.

#include <navee/core/dtype.hpp>
#include <navee/gguf/reader.hpp>

#include "support/run_command.hpp"
#include "support/shared_data.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace navee {
namespace {

const std::filesystem::path kBinary = test::navee_binary();

int navee_exit_code(const std::vector<std::string>& args) { return test::run_navee(args, test::Stderr::Drop).exit_code; }

std::filesystem::path temp_output(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / fmt::format("navee_quantize_test_{}", name);
}

// Every tensor of `reference` is in `made` with the same shape, type and bytes, in the same order.
void expect_same_tensors(const gguf::Reader& made, const gguf::Reader& reference) {
  ASSERT_EQ(made.tensors().size(), reference.tensors().size());
  for (size_t i = 0; i < reference.tensors().size(); ++i) {
    const gguf::TensorInfo& r = reference.tensors()[i];
    const gguf::TensorInfo& m = made.tensors()[i];
    SCOPED_TRACE(r.name);
    ASSERT_EQ(m.name, r.name);
    ASSERT_EQ(m.ne, r.ne);
    ASSERT_EQ(dtype_name(m.type), dtype_name(r.type));
    const auto a = made.tensor_data(m);
    const auto b = reference.tensor_data(r);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "bytes differ";
  }
}

void check_reproduces(const std::string& type, const std::string& fixture, int64_t file_type) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-f32.gguf");
  NAVEE_REQUIRE_SHARED(fmt::format("fixtures/models/{}", fixture));
  ASSERT_TRUE(std::filesystem::exists(kBinary)) << kBinary << " is not built (target navee_cli)";
  const auto out = temp_output(fmt::format("{}.gguf", type));
  std::filesystem::remove(out);
  const std::string input = test::shared_path("fixtures/models/tiny-llama-f32.gguf").string();
  ASSERT_EQ(navee_exit_code({"quantize", input, out.string(), type}), 0);

  const auto made = gguf::Reader::open(out);
  const auto reference = gguf::Reader::open(test::shared_path(fmt::format("fixtures/models/{}", fixture)));
  expect_same_tensors(*made, *reference);
  EXPECT_EQ(made->get_int("general.file_type"), file_type);
  EXPECT_EQ(made->get_int("general.quantization_version"), 2);
  EXPECT_EQ(made->get_string("general.architecture"), reference->get_string("general.architecture"));
  EXPECT_EQ(made->get_int("llama.block_count"), reference->get_int("llama.block_count"));
  std::filesystem::remove(out);
}

TEST(QuantizeCommand, Q8_0ReproducesTheFixture) { check_reproduces("q8_0", "tiny-llama-q8_0.gguf", 7); }

TEST(QuantizeCommand, Q4_0ReproducesTheFixture) { check_reproduces("q4_0", "tiny-llama-q4_0.gguf", 2); }

// The mix: Q4_K, with Q6_K for output.weight and for attn_v/ffn_down in blocks 2 and 3 of 4.
TEST(QuantizeCommand, Q4_K_MReproducesTheFixture) { check_reproduces("q4_k_m", "tiny-llama-q4_k_m.gguf", 15); }

TEST(QuantizeCommand, Q5_K_MReproducesTheFixture) { check_reproduces("q5_k_m", "tiny-llama-q5_k_m.gguf", 17); }

TEST(QuantizeCommand, OtherSingleTypesReproduceTheFixtures) {
  check_reproduces("q4_1", "tiny-llama-q4_1.gguf", 3);
  check_reproduces("q5_0", "tiny-llama-q5_0.gguf", 8);
  check_reproduces("q5_1", "tiny-llama-q5_1.gguf", 9);
  check_reproduces("q6_k", "tiny-llama-q6_k.gguf", 18);
}

TEST(QuantizeCommand, F16AndBf16ReproduceTheFixtures) {
  check_reproduces("f16", "tiny-llama-f16.gguf", 1);
  check_reproduces("bf16", "tiny-llama-bf16.gguf", 32);
}

TEST(QuantizeCommand, RefusesUnknownTypesAndMissingFiles) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-f32.gguf");
  ASSERT_TRUE(std::filesystem::exists(kBinary)) << kBinary << " is not built (target navee_cli)";
  const std::string input = test::shared_path("fixtures/models/tiny-llama-f32.gguf").string();
  const auto out = temp_output("refused.gguf");
  std::filesystem::remove(out);
  EXPECT_NE(navee_exit_code({"quantize", input, out.string(), "iq2_xxs"}), 0);
  EXPECT_NE(navee_exit_code({"quantize", "/nonexistent/model.gguf", out.string(), "q8_0"}), 0);
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace navee
