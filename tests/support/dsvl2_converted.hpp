#pragma once
// The DeepSeek-VL2 fixture folders (../shared/fixtures/models/deepseek-vl2/CKPT) through navee's own
// converter, once per test program, checkpoint and types: the files users get from `navee convert`.

#include "support/shared_data.hpp"

#include <navee/core/dtype.hpp>
#include <navee/hf/convert.hpp>

#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <system_error>

namespace navee::test {

struct Dsvl2Converted {
  std::filesystem::path text, mmproj;
};

// Converting takes ~0.1 s per checkpoint; the files are removed when the program exits.
inline const Dsvl2Converted& dsvl2_converted(const std::string& ckpt, DType text_type = DType::BF16,
                                             DType mmproj_type = DType::F16) {
  struct Store {
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("navee-dsvl2-converted-" + std::to_string(std::random_device{}()));
    std::map<std::string, Dsvl2Converted> files;
    ~Store() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static Store store;
  const std::string key = ckpt + "-" + std::string(dtype_name(text_type)) + "-" + std::string(dtype_name(mmproj_type));
  if (auto it = store.files.find(key); it != store.files.end()) return it->second;
  std::filesystem::create_directories(store.dir);
  hf::ConvertOptions o;
  o.hf_dir = shared_path("fixtures/models/deepseek-vl2/" + ckpt);
  o.text_out = store.dir / (key + ".gguf");
  o.mmproj_out = store.dir / (key + "-mmproj.gguf");
  o.text_type = text_type;
  o.mmproj_type = mmproj_type;
  hf::convert_deepseek_vl2(o);
  return store.files[key] = {o.text_out, o.mmproj_out};
}

}  // namespace navee::test
