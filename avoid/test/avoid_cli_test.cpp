// SPDX-License-Identifier: Apache-2.0
// `tofpilot avoid` as a user starts it: help and bad options (no DDS traffic: these exit
// before a participant is created; the participant itself is tested in tests/, in a netns).
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "testing/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using tofpilot::testing::CommandResult;

const fs::path kTofpilot = fs::path(TOFPILOT_BIN_DIR) / "tofpilot";

class AvoidCliTest : public ::testing::Test {
 protected:
  CommandResult run(const std::string& args) {
    return tofpilot::testing::run_command(kTofpilot, args, scratch_.path());
  }
  tofpilot::testing::ScratchDir scratch_{"tofpilot_avoid_cli"};
};

TEST_F(AvoidCliTest, HelpExplainsTheTopicsAndOptions) {
  const CommandResult r = run("avoid --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"tofpilot/depth", "tofpilot/command", "--drones", "--lockstep",
                           "--auto-takeoff", "--dds", "127.0.0.1"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  }
}

TEST_F(AvoidCliTest, BadDroneListIsRefusedWithTheItemNamed) {
  const CommandResult r = run("avoid --drones 1,x7");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--drones"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'x7'"), std::string::npos) << r.err;
  EXPECT_EQ(run("avoid --drones 70000").exit_code, 2);
  EXPECT_NE(run("avoid --vmax 9").exit_code, 0);
  EXPECT_NE(run("avoid --policy other").exit_code, 0);
}

}  // namespace
