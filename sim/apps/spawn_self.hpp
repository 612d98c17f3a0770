// SPDX-License-Identifier: Apache-2.0
// Starting another `tofpilot` command as a child process (`tofpilot demo`, `tofpilot bench loop`).
#pragma once

#include <string>
#include <vector>

#include <sys/types.h>

namespace tofpilot::sim::cli {

/// Runs this executable with `args` (e.g. {"avoid", "--lockstep"}), stdin from /dev/null and
/// stdout / stderr to the given files (truncated; "" keeps ours; the same path for both is
/// fine). @throws std::runtime_error when fork fails.
pid_t spawn_self(const std::vector<std::string>& args, const std::string& stdout_path,
                 const std::string& stderr_path);

/// User + system CPU time of a live process so far, in s (from /proc/<pid>/stat; 0 if gone).
double cpu_seconds_of(pid_t pid);

}  // namespace tofpilot::sim::cli
