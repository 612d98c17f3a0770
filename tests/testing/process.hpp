// SPDX-License-Identifier: Apache-2.0
// A child process for tests that run participants as separate programs: host::ChildProcess
// (signalled, waited for with a bound, killed by the destructor if still running) with its
// stdout and stderr appended to one log file the test can read.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tofpilot/host/child_process.hpp"

namespace tofpilot::testing {

class ChildProcess final : public host::ChildProcess {
 public:
  /// Starts `program args...` with stdout and stderr appended to `log`, stdin from /dev/null;
  /// with `stdout_file`, stdout goes there instead (a command's --json output, say).
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
               const std::filesystem::path& log, const std::filesystem::path& stdout_file = {})
      : host::ChildProcess(
            program, args,
            {stdout_file.empty() ? log.string() : stdout_file.string(), log.string()}),
        log_(log) {}

  /// The log so far.
  [[nodiscard]] std::string log() const;

 private:
  std::filesystem::path log_;
};

}  // namespace tofpilot::testing
