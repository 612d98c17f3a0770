// SPDX-License-Identifier: Apache-2.0
// Running the `tofpilot` executable from tests as a user would: exit code, stdout, stderr, in a
// scratch directory of the test's own.
#pragma once

#include <filesystem>
#include <string>

namespace tofpilot::testing {

struct CommandResult {
  int exit_code = -1;  ///< -1 when the command did not exit normally
  std::string out;
  std::string err;
};

/// The whole file as bytes ("" when it cannot be read).
[[nodiscard]] std::string slurp(const std::filesystem::path& path);

/// A fresh directory for one test (named after the process and the running test), removed by
/// the destructor.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  /// Writes `text` to <dir>/<name> and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

/// Runs `<program> <args>` through the shell with stdin from /dev/null, capturing stdout and
/// stderr through files in `scratch`. `args` is shell text (quote it yourself).
[[nodiscard]] CommandResult run_command(const std::filesystem::path& program,
                                        const std::string& args,
                                        const std::filesystem::path& scratch);

}  // namespace tofpilot::testing
