// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/host/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include "tofpilot/host/error.hpp"

namespace tofpilot::host {
namespace {

double seconds_of(const timeval& t) {
  return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
}

// In the child, between fork and exec: only async-signal-safe calls (no allocation).
void redirect_or_exit(const char* path, int fd, int flags) {
  if (path[0] == '\0') return;
  const int f = open(path, flags, 0644);
  if (f < 0) _exit(126);
  dup2(f, fd);
  close(f);
}

/// A bare name ("ddsperf") found on PATH, as a shell would, before the fork (execvp may
/// allocate); the name itself if it is not found, which then fails to run (127).
std::string resolve(const std::filesystem::path& program) {
  const std::string name = program.string();
  if (name.find('/') != std::string::npos) return name;
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t colon = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, colon - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    start = colon + 1;
  }
  return name;
}

}  // namespace

ChildProcess::ChildProcess(const std::filesystem::path& program,
                           const std::vector<std::string>& args, const ChildOutput& output)
    : ChildProcess(program, program.string(), args, output) {}

ChildProcess ChildProcess::self(const std::vector<std::string>& args, const ChildOutput& output) {
  return ChildProcess("/proc/self/exe", "tofpilot", args, output);
}

ChildProcess::ChildProcess(const std::filesystem::path& program, const std::string& argv0,
                           const std::vector<std::string>& args, const ChildOutput& output) {
  std::vector<std::string> argv_s{argv0};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string path = resolve(program);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) {
    throw Error("cannot start `" + argv0 + (args.empty() ? "" : " " + args.front()) +
                "`: " + std::strerror(errno));
  }
  if (pid_ == 0) {
    // Dies with its parent, however the parent ends (kill -9 included): a `tofpilot demo`
    // killed hard must not leave `avoid` or `ground monitor` running. SIGTERM, so that a
    // tofpilot child still stops cleanly (a recorder closes its file). If the parent is already
    // gone, the signal would never come.
    if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(125);
    redirect_or_exit("/dev/null", STDIN_FILENO, O_RDONLY);
    // O_APPEND: both streams may share one file without overwriting each other.
    redirect_or_exit(output.stdout_path.c_str(), STDOUT_FILENO, O_WRONLY | O_CREAT | O_APPEND);
    redirect_or_exit(output.stderr_path.c_str(), STDERR_FILENO, O_WRONLY | O_CREAT | O_APPEND);
    execv(path.c_str(), argv.data());
    _exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (running()) {
    kill(pid_, SIGKILL);
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)),
      exited_(other.exited_),
      exit_code_(other.exit_code_),
      term_signal_(other.term_signal_),
      cpu_s_(other.cpu_s_) {}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    ChildProcess gone(std::move(*this));  // kills and reaps what this held
    pid_ = std::exchange(other.pid_, -1);
    exited_ = other.exited_;
    exit_code_ = other.exit_code_;
    term_signal_ = other.term_signal_;
    cpu_s_ = other.cpu_s_;
  }
  return *this;
}

void ChildProcess::record_exit(int status, double cpu_s) noexcept {
  exited_ = true;
  cpu_s_ = cpu_s;
  if (WIFEXITED(status)) {
    exit_code_ = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    term_signal_ = WTERMSIG(status);
  }
}

bool ChildProcess::running() {
  if (exited_ || pid_ <= 0) return false;
  int status = 0;
  struct rusage usage {};
  pid_t r = 0;
  do {
    r = wait4(pid_, &status, WNOHANG, &usage);
  } while (r < 0 && errno == EINTR);
  if (r == pid_) {
    record_exit(status, seconds_of(usage.ru_utime) + seconds_of(usage.ru_stime));
  } else if (r < 0) {
    exited_ = true;  // ECHILD: reaped elsewhere; its status is unknown
  }
  return !exited_;
}

void ChildProcess::signal(int sig) {
  if (running()) kill(pid_, sig);
}

bool ChildProcess::wait_for_exit(std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (running()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

int ChildProcess::wait() {
  if (running()) {
    int status = 0;
    struct rusage usage {};
    pid_t r = 0;
    do {
      r = wait4(pid_, &status, 0, &usage);
    } while (r < 0 && errno == EINTR);
    if (r == pid_) {
      record_exit(status, seconds_of(usage.ru_utime) + seconds_of(usage.ru_stime));
    } else {
      exited_ = true;
    }
  }
  return exit_code_;
}

bool ChildProcess::stop(std::chrono::milliseconds grace) {
  if (!running()) return true;
  kill(pid_, SIGINT);
  if (wait_for_exit(grace)) return true;
  kill(pid_, SIGKILL);
  wait();
  return false;
}

std::string ChildProcess::exit_text() const {
  if (!exited_) return "running";
  if (term_signal_ != 0) return "killed by signal " + std::to_string(term_signal_);
  if (exit_code_ < 0) return "exit status unknown";
  return "exit " + std::to_string(exit_code_);
}

double ChildProcess::cpu_seconds_so_far() const {
  if (pid_ <= 0) return 0.0;
  std::ifstream in("/proc/" + std::to_string(pid_) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double utime = 0.0;
  double stime = 0.0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {  // field 3 is the state
    if (i == 14) utime = std::stod(f);
    if (i == 15) stime = std::stod(f);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace tofpilot::host
