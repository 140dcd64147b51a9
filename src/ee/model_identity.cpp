#include <navee/ee/model_identity.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/file_hash.hpp>

namespace navee {

namespace {

std::string string_meta(const gguf::Reader& f, const std::string& key) {
  const auto* v = f.find(key);
  const std::string* str = v != nullptr ? v->as_string() : nullptr;
  return str != nullptr ? *str : std::string();
}

}  // namespace

ModelIdentity identify_model_files(const std::filesystem::path& model_path, const LlamaModel& model,
                                   const std::filesystem::path& mmproj_path) {
  ModelIdentity id;
  id.model_path = model_path.string();
  id.model_sha256 = sha256_file(model_path);
  if (!mmproj_path.empty()) {
    id.mmproj_path = mmproj_path.string();
    id.mmproj_sha256 = sha256_file(mmproj_path);
  }
  id.architecture = string_meta(model.file(), "general.architecture");
  id.name = string_meta(model.file(), "general.name");
  id.n_layers = model.n_layer();
  return id;
}

}  // namespace navee
