// Dequantization of one fixture tensor per weight type against ../shared/golden/dequant, bit for bit.

#include <navee/core/dtype.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>

#include "support/shared_data.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <bit>
#include <cctype>
#include <fstream>
#include <string>
#include <vector>

namespace navee {
namespace {

std::string lowercase(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(DequantGolden, EveryTypeMatchesTheReferenceBitForBit) {
  NAVEE_REQUIRE_SHARED("golden/dequant/index.json");
  std::ifstream in(test::shared_path("golden/dequant/index.json"));
  const auto index = nlohmann::json::parse(in);
  ASSERT_GE(index.size(), 12u);

  for (const auto& [key, entry] : index.items()) {
    SCOPED_TRACE(key);
    const auto file = entry.at("file").get<std::string>();
    const auto tensor_name = entry.at("tensor").get<std::string>();
    const auto type_name = entry.at("type").get<std::string>();
    const auto reader = gguf::Reader::open(test::shared_path(file));
    const gguf::TensorInfo& t = reader->require_tensor(tensor_name);

    const auto expected_type = dtype_from_name(type_name);
    ASSERT_TRUE(expected_type.has_value()) << type_name;
    ASSERT_EQ(t.type, *expected_type) << file << " " << tensor_name;
    ASSERT_EQ(t.ne, entry.at("ne").get<std::vector<int64_t>>());
    ASSERT_EQ(t.n_elements(), entry.at("values").get<int64_t>());

    const auto golden = test::read_f32_file(test::shared_path("golden/dequant/" + lowercase(type_name) + ".f32"));
    ASSERT_EQ(static_cast<int64_t>(golden.size()), t.n_elements());

    // Row by row, as the engine does it.
    const auto data = reader->tensor_data(t);
    const size_t row_bytes = dtype_row_bytes(t.type, t.ne[0]);
    ASSERT_EQ(data.size(), row_bytes * static_cast<size_t>(t.rows()));
    std::vector<float> values(golden.size());
    for (int64_t r = 0; r < t.rows(); ++r) {
      dequantize_row(t.type, data.data() + static_cast<size_t>(r) * row_bytes, values.data() + r * t.ne[0],
                     t.ne[0]);
    }
    int64_t mismatches = 0;
    int64_t first = -1;
    for (size_t i = 0; i < values.size(); ++i) {
      if (std::bit_cast<uint32_t>(values[i]) != std::bit_cast<uint32_t>(golden[i])) {
        if (first < 0) first = static_cast<int64_t>(i);
        ++mismatches;
      }
    }
    EXPECT_EQ(mismatches, 0) << type_name << ": first mismatch at " << first << ": got "
                             << (first >= 0 ? values[static_cast<size_t>(first)] : 0.0f) << ", expected "
                             << (first >= 0 ? golden[static_cast<size_t>(first)] : 0.0f);
  }
}

}  // namespace
}  // namespace navee
