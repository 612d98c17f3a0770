// SPDX-License-Identifier: Apache-2.0
// The one exception base of tofpilot's host code (docs/style.md, "Errors"): what setting up
// can throw (a participant that cannot be created, a file that cannot be read or parsed, a bad
// configuration), with a message that names what and where. Each component derives its own
// (DdsError, WorldError, DatasetError, McapError, ...), so a command can catch one kind or all.
// Per-sample paths never throw: they return Outcome (tofpilot/host/outcome.hpp).
#pragma once

#include <stdexcept>

namespace tofpilot {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tofpilot
