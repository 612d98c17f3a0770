// SPDX-License-Identifier: Apache-2.0
// The exit statuses every `tofpilot` command uses (docs/cli.md).
#pragma once

namespace tofpilot::host {

inline constexpr int kExitOk = 0;
/// The command ran but something failed or was lost: samples not written, frames that differ,
/// a damaged file, a participant that could not start.
inline constexpr int kExitRuntime = 1;
/// Bad arguments or input (an unknown world, a malformed config): nothing was done.
inline constexpr int kExitUsage = 2;
/// A command stopped by a signal exits with 128 + the signal number, as a shell reports it.
[[nodiscard]] constexpr int exit_code_for_signal(int sig) noexcept { return 128 + sig; }

}  // namespace tofpilot::host
