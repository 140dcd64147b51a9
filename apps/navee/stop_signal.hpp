#pragma once
// SIGINT/SIGTERM as a request to stop (long runs finish what they hold and write their outputs): one
// flag, the only state a signal handler may share safely.

#include <atomic>

namespace navee::cli {

std::atomic<bool>& stop_requested();
// Installs the handlers (and clears the flag).
void install_stop_handlers();

}  // namespace navee::cli
