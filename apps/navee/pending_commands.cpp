// TEMPORARY during parallel development: commands whose files have not landed yet. Each command's
// owner deletes its line here when its own file defines the function. This file must be empty (and then
// deleted) before the work is submitted.
#include "commands.hpp"

namespace navee::cli {
void register_info(CLI::App&) {}
void register_tokenize(CLI::App&) {}
void register_logits(CLI::App&) {}
void register_generate(CLI::App&) {}
void register_quantize(CLI::App&) {}
void register_bench_exits(CLI::App&) {}
void register_nav(CLI::App&) {}
}  // namespace navee::cli
