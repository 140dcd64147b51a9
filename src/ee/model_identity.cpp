#include <navee/ee/model_identity.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/file_hash.hpp>

namespace navee {

ModelIdentity identify_model_files(const std::filesystem::path& model_path, const LlamaModel& model,
                                   const std::filesystem::path& mmproj_path) {
  ModelIdentity id;
  id.model_path = model_path.string();
  id.model_sha256 = sha256_file(model_path);
  if (!mmproj_path.empty()) {
    id.mmproj_path = mmproj_path.string();
    id.mmproj_sha256 = sha256_file(mmproj_path);
  }
  id.architecture = model.hparams().architecture;
  id.name = model.file().get_string("general.name").value_or("");
  id.n_layers = model.n_layer();
  return id;
}

}  // namespace navee
