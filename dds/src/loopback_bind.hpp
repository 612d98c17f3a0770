// SPDX-License-Identifier: Apache-2.0
// Private: keeps Cyclone DDS 0.10's receive sockets on loopback. Its configuration chooses the
// interface it sends on and announces, but it binds its unicast receive sockets (discovery and
// data, ports 7410 + ...) to 0.0.0.0 whatever the configuration says, so that a "localhost"
// participant would still listen on every interface. While a LoopbackBindScope is alive on a
// thread, a bind() of that thread to the IPv4 wildcard address binds to 127.0.0.1 instead;
// binds of other threads, and of this thread outside the scope, are untouched.
#pragma once

namespace tofpilot::dds::detail {

class LoopbackBindScope {
 public:
  LoopbackBindScope() noexcept;
  ~LoopbackBindScope();
  LoopbackBindScope(const LoopbackBindScope&) = delete;
  LoopbackBindScope& operator=(const LoopbackBindScope&) = delete;

  /// Wildcard binds this thread turned into loopback binds so far (for tests).
  [[nodiscard]] static unsigned long rewritten() noexcept;
};

}  // namespace tofpilot::dds::detail
