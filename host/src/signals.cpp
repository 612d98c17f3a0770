// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/host/signals.hpp"

#include <signal.h>

namespace tofpilot::host {
namespace {

// Lock-free atomics: the only state a signal handler may touch.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
  g_stop = true;
}

}  // namespace

std::atomic<bool>& catch_stop_signals() noexcept {
  g_stop = false;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

std::atomic<bool>& stop_flag() noexcept { return g_stop; }

int stop_signal() noexcept { return g_signal.load(); }

}  // namespace tofpilot::host
