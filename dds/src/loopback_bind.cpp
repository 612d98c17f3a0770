// SPDX-License-Identifier: Apache-2.0
// The process's bind(): libddsc.so calls it through the PLT, and a definition in the executable
// comes first in symbol lookup (the linker exports it because a shared library in the link
// references it). Everything else goes straight to the system call, as glibc's bind does.
#include "loopback_bind.hpp"

#include <unistd.h>

#include <atomic>
#include <cstring>

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/syscall.h>

namespace tofpilot::dds::detail {
namespace {

thread_local int t_scopes = 0;
std::atomic<unsigned long> g_rewritten{0};

}  // namespace

LoopbackBindScope::LoopbackBindScope() noexcept { ++t_scopes; }
LoopbackBindScope::~LoopbackBindScope() { --t_scopes; }
unsigned long LoopbackBindScope::rewritten() noexcept { return g_rewritten.load(); }

}  // namespace tofpilot::dds::detail

extern "C" int bind(int fd, const sockaddr* addr, socklen_t len) noexcept {
  using tofpilot::dds::detail::g_rewritten;
  using tofpilot::dds::detail::t_scopes;
  if (t_scopes > 0 && addr != nullptr && addr->sa_family == AF_INET &&
      len >= static_cast<socklen_t>(sizeof(sockaddr_in))) {
    sockaddr_in in{};
    std::memcpy(&in, addr, sizeof in);
    if (in.sin_addr.s_addr == htonl(INADDR_ANY)) {
      in.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      g_rewritten.fetch_add(1);
      return static_cast<int>(syscall(SYS_bind, fd, &in, sizeof in));
    }
  }
  return static_cast<int>(syscall(SYS_bind, fd, addr, len));
}
