// TEMPORARY during parallel development: commands whose files have not landed yet. Each command's
// owner deletes its line here when its own file defines the function. This file must be empty (and then
// deleted) before the work is submitted.
#include "commands.hpp"

namespace navee::cli {
}  // namespace navee::cli
