// SPDX-License-Identifier: Apache-2.0
// Waiting in tests for something other threads (the middleware, a participant) will do: poll a
// condition until it holds or a bounded time passes. Never sleep-and-hope.
#pragma once

#include <chrono>
#include <thread>

namespace tofpilot::testing {

/// Polls `done()` every 5 ms; true as soon as it holds, false after `limit`.
template <typename F>
bool eventually(F&& done, std::chrono::milliseconds limit = std::chrono::milliseconds(10000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace tofpilot::testing
