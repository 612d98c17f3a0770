// SPDX-License-Identifier: Apache-2.0
// Ctrl-C for commands that run until stopped: SIGINT and SIGTERM set one process-wide flag
// (and remember which signal came) instead of ending the process, so the command can close its
// files and participants cleanly.
#pragma once

#include <atomic>

namespace tofpilot::host {

/// Clears the flag and installs the handlers for SIGINT and SIGTERM (system calls restart
/// after them). Returns the flag, the same one as stop_flag().
std::atomic<bool>& catch_stop_signals() noexcept;
/// Set by SIGINT or SIGTERM after catch_stop_signals(); commands may also set it themselves to
/// stop their own threads.
[[nodiscard]] std::atomic<bool>& stop_flag() noexcept;
/// The signal that set the flag (SIGINT or SIGTERM), 0 if none since catch_stop_signals().
[[nodiscard]] int stop_signal() noexcept;

}  // namespace tofpilot::host
