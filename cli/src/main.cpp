// SPDX-License-Identifier: Apache-2.0
// build/bin/tofpilot: the command tree of cli/src/app.cpp.
#include "tofpilot/cli/app.hpp"

int main(int argc, char** argv) {
  CLI::App app;
  int exit_code = 0;
  tofpilot::cli::build_app(app, &exit_code);
  return tofpilot::cli::run(app, argc, argv, &exit_code);
}
