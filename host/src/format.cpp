// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/host/format.hpp"

#include <array>
#include <cstdio>

namespace tofpilot::host {

std::string fixed(double v, int decimals) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, v);
  return buf.data();
}

}  // namespace tofpilot::host
