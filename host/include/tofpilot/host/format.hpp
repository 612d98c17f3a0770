// SPDX-License-Identifier: Apache-2.0
// Number formatting for command output.
#pragma once

#include <string>

namespace tofpilot::host {

/// `v` with exactly `decimals` decimals ("%.*f").
[[nodiscard]] std::string fixed(double v, int decimals);

}  // namespace tofpilot::host
