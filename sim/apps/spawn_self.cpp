// SPDX-License-Identifier: Apache-2.0
#include "spawn_self.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace tofpilot::sim::cli {

pid_t spawn_self(const std::vector<std::string>& args, const std::string& stdout_path,
                 const std::string& stderr_path) {
  std::vector<std::string> argv_s{"tofpilot"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    throw std::runtime_error("cannot start `tofpilot " + args.front() +
                             "`: " + std::strerror(errno));
  }
  if (pid == 0) {
    const auto redirect = [](const std::string& path, int fd, int flags) {
      if (path.empty()) return;
      const int f = open(path.c_str(), flags, 0644);
      if (f < 0) _exit(126);
      dup2(f, fd);
      close(f);
    };
    redirect("/dev/null", STDIN_FILENO, O_RDONLY);
    // O_APPEND: both streams may share one file without overwriting each other.
    redirect(stdout_path, STDOUT_FILENO, O_WRONLY | O_CREAT | O_APPEND);
    redirect(stderr_path, STDERR_FILENO, O_WRONLY | O_CREAT | O_APPEND);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  return pid;
}

double cpu_seconds_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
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

}  // namespace tofpilot::sim::cli
