// SPDX-License-Identifier: Apache-2.0
// A program run as a child process (`tofpilot demo`, the benches, the process tests): stdin
// from /dev/null, output to files, signalled, waited for with a bound, and never left behind:
// destroying one that still runs kills (SIGKILL) and reaps it, and it gets SIGTERM when its
// parent dies, however the parent ends (PR_SET_PDEATHSIG). Linux sends that signal when the
// *thread* that started the child ends: start children from a thread that outlives them.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace tofpilot::host {

/// Where a child's standard output and error go: appended to these files (created when
/// missing; the same path for both is fine); "" keeps the parent's.
struct ChildOutput {
  std::string stdout_path;
  std::string stderr_path;
};

class ChildProcess {
 public:
  /// Starts `program args...` (a bare name is looked up on PATH).
  /// @throws tofpilot::Error when the process cannot be created.
  /// A program that cannot be executed exits with 127 (126: an output file cannot be opened;
  /// 125: the parent was gone before the child could ask to die with it).
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
               const ChildOutput& output = {});
  /// This executable (argv[0] "tofpilot") with `args`, e.g. {"avoid", "--lockstep"}.
  [[nodiscard]] static ChildProcess self(const std::vector<std::string>& args,
                                         const ChildOutput& output = {});
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] int pid() const noexcept { return pid_; }
  /// Still running (reaps it if it has exited).
  bool running();
  /// Sends `sig` if it still runs.
  void signal(int sig);
  /// Waits up to `limit` for the exit; true if it exited.
  bool wait_for_exit(std::chrono::milliseconds limit);
  /// Waits for the exit however long it takes; returns exit_code().
  int wait();
  /// SIGINT, then up to `grace` for it to exit, then SIGKILL. True if it exited by itself.
  bool stop(std::chrono::milliseconds grace);

  /// The exit status once exited; -1 if killed by a signal, still running or unknown.
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }
  /// Exited by itself with status 0.
  [[nodiscard]] bool exited_cleanly() const noexcept { return exited_ && exit_code_ == 0; }
  /// "exit 3", "killed by signal 9", "running" or "exit status unknown".
  [[nodiscard]] std::string exit_text() const;
  /// User + system CPU time the process used, known once it has exited (0 before).
  [[nodiscard]] double cpu_seconds() const noexcept { return cpu_s_; }
  /// User + system CPU time so far of a running process (from /proc; 0 once it is gone).
  [[nodiscard]] double cpu_seconds_so_far() const;

 private:
  ChildProcess(const std::filesystem::path& program, const std::string& argv0,
               const std::vector<std::string>& args, const ChildOutput& output);
  void record_exit(int status, double cpu_s) noexcept;

  int pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  int term_signal_ = 0;  // the signal that ended it (0: exited, or unknown)
  double cpu_s_ = 0.0;
};

}  // namespace tofpilot::host
