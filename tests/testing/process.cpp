// SPDX-License-Identifier: Apache-2.0
#include "testing/process.hpp"

#include "testing/cli_runner.hpp"

namespace tofpilot::testing {

std::string ChildProcess::log() const { return slurp(log_); }

}  // namespace tofpilot::testing
