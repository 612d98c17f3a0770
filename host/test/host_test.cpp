// SPDX-License-Identifier: Apache-2.0
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tofpilot/host/child_process.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"

namespace tofpilot::host {
namespace {

using namespace std::chrono_literals;

std::filesystem::path scratch_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("tofpilot_host_test_" + std::to_string(getpid()) + "_" + name);
}

TEST(ChildProcessTest, ExitStatusAndOutputFile) {
  const auto out = scratch_file("out");
  std::filesystem::remove(out);
  ChildProcess c("/bin/sh", {"-c", "echo hello; echo oops >&2; exit 3"},
                 {out.string(), out.string()});
  EXPECT_EQ(c.wait(), 3);
  EXPECT_FALSE(c.exited_cleanly());
  EXPECT_EQ(c.exit_text(), "exit 3");
  EXPECT_EQ(read_file(out), "hello\noops\n");
  std::filesystem::remove(out);
}

TEST(ChildProcessTest, StdinIsEmpty) {
  ChildProcess c("/bin/sh", {"-c", "read line && exit 1; exit 0"});
  EXPECT_TRUE(c.wait_for_exit(10s));
  EXPECT_TRUE(c.exited_cleanly());
}

/// A shell that sets `trap` for SIGINT, says so in its output file, then loops; returns once it
/// has said so (bounded: 10 s).
ChildProcess trapping_shell(const std::string& trap, const std::filesystem::path& out) {
  std::filesystem::remove(out);
  ChildProcess c("/bin/sh", {"-c", trap + "; echo ready; while :; do sleep 0.05; done"},
                 {out.string(), ""});
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (read_file(out) != "ready\n" && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(read_file(out), "ready\n");
  return c;
}

TEST(ChildProcessTest, StopSendsSigintThenKills) {
  const auto out = scratch_file("trap");
  // Ignores SIGINT: stop() must fall back to SIGKILL after the grace time.
  ChildProcess stubborn = trapping_shell("trap '' INT", out);
  EXPECT_FALSE(stubborn.stop(200ms));
  EXPECT_FALSE(stubborn.running());
  EXPECT_EQ(stubborn.exit_code(), -1);
  EXPECT_EQ(stubborn.exit_text(), "killed by signal " + std::to_string(SIGKILL));
  // Honours SIGINT: exits by itself within the grace time.
  ChildProcess polite = trapping_shell("trap 'exit 0' INT", out);
  EXPECT_TRUE(polite.stop(10s));
  EXPECT_TRUE(polite.exited_cleanly());
  std::filesystem::remove(out);
}

TEST(ChildProcessTest, DestructorKillsARunningChild) {
  int pid = -1;
  {
    ChildProcess c("/bin/sh", {"-c", "while :; do sleep 0.05; done"});
    pid = c.pid();
    EXPECT_TRUE(c.running());
  }
  EXPECT_NE(kill(pid, 0), 0);  // reaped: no such process
}

TEST(ChildProcessTest, AProgramThatCannotRunExits127) {
  ChildProcess c("/nonexistent/program", {});
  EXPECT_EQ(c.wait(), 127);
  ChildProcess on_path("tofpilot-no-such-program-on-path", {});
  EXPECT_EQ(on_path.wait(), 127);
}

TEST(ChildProcessTest, MovedChildIsOwnedOnce) {
  ChildProcess a("/bin/sh", {"-c", "exit 4"});
  ChildProcess b(std::move(a));
  EXPECT_EQ(b.wait(), 4);
  EXPECT_EQ(a.pid(), -1);  // NOLINT(bugprone-use-after-move): the moved-from state is defined
  EXPECT_FALSE(a.running());
}

TEST(ChildProcessTest, CpuTimeOfABusyChild) {
  ChildProcess c("/bin/sh", {"-c", "i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done"});
  EXPECT_EQ(c.wait(), 0);
  EXPECT_GT(c.cpu_seconds(), 0.0);
}

TEST(StopSignalsTest, SigintAndSigtermSetTheFlagAndAreRemembered) {
  std::atomic<bool>& stop = catch_stop_signals();
  EXPECT_FALSE(stop);
  EXPECT_EQ(stop_signal(), 0);
  ASSERT_EQ(raise(SIGTERM), 0);
  EXPECT_TRUE(stop_flag());
  EXPECT_EQ(stop_signal(), SIGTERM);
  catch_stop_signals();  // clears
  EXPECT_FALSE(stop);
  ASSERT_EQ(raise(SIGINT), 0);
  EXPECT_TRUE(stop);
  EXPECT_EQ(stop_signal(), SIGINT);
  EXPECT_EQ(exit_code_for_signal(SIGINT), 130);
}

TEST(FormatTest, FixedDecimals) {
  EXPECT_EQ(fixed(3.14159, 2), "3.14");
  EXPECT_EQ(fixed(2.5, 0), "2");  // round half to even, as printf
  EXPECT_EQ(fixed(-0.001, 1), "-0.0");
}

TEST(FormatTest, WriteFileRoundTripsAndReportsFailure) {
  const std::filesystem::path path = scratch_file("write");
  std::ostringstream err;
  const std::string bytes("a\nb\0c", 5);  // binary: a NUL and a newline kept as they are
  ASSERT_TRUE(write_file(path, bytes, err));
  EXPECT_EQ(read_file(path), bytes);
  EXPECT_TRUE(err.str().empty());
  std::filesystem::remove(path);

  const std::filesystem::path missing_dir = scratch_file("no_such_dir") / "out.svg";
  EXPECT_FALSE(write_file(missing_dir, "x", err));
  EXPECT_NE(err.str().find(missing_dir.string()), std::string::npos);
}

}  // namespace
}  // namespace tofpilot::host
