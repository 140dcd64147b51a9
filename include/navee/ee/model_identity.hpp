#pragma once
// What a profile or an exit table says it was made with: the files' SHA-256, the architecture and the
// layer count. Profiling records it; the runtime compares it before trusting an exit table.

#include <navee/ee/profile.hpp>
#include <navee/model/llama_model.hpp>

#include <filesystem>

namespace navee {

// Hashes both files (an empty mmproj path: text only) and reads general.architecture / general.name.
ModelIdentity identify_model_files(const std::filesystem::path& model_path, const LlamaModel& model,
                                   const std::filesystem::path& mmproj_path);

}  // namespace navee
