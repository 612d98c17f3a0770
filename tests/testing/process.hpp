// SPDX-License-Identifier: Apache-2.0
// A child process for tests that run participants as separate programs: started with its
// output in a file, signalled, and waited for with a bound (never left behind: the destructor
// kills it).
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace tofpilot::testing {

class ChildProcess {
 public:
  /// Starts `program args...` with stdout and stderr appended to `log`, stdin from /dev/null.
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
               const std::filesystem::path& log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] int pid() const noexcept { return pid_; }
  /// Still running (reaps it if it has exited).
  bool running();
  void signal(int sig);
  /// Waits up to `limit` for the exit; true if it exited. exit_code(): -1 if killed by a signal.
  bool wait_for_exit(std::chrono::milliseconds limit);
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }
  /// User + system CPU time the process used, known once it has exited (0 before).
  [[nodiscard]] double cpu_seconds() const noexcept { return cpu_s_; }
  /// The log so far.
  [[nodiscard]] std::string log() const;

 private:
  int pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  double cpu_s_ = 0.0;
  std::filesystem::path log_;
};

}  // namespace tofpilot::testing
