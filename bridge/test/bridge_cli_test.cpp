// SPDX-License-Identifier: Apache-2.0
// `tofpilot bridge` refuses what it cannot fly before it starts: a bad config, a wrong URI, a
// missing Crazyradio - each with an error naming it and the exit code (2 usage, 1 runtime).
// Opens no sockets: every case stops before the DDS participant.
#include <gtest/gtest.h>

#include "testing/cli_runner.hpp"

namespace tofpilot {
namespace {

const std::filesystem::path kTofpilot = TOFPILOT_BIN_DIR "/tofpilot";

class BridgeCli : public ::testing::Test {
 protected:
  testing::ScratchDir scratch_{"bridge_cli"};
  testing::CommandResult run(const std::string& args) {
    return testing::run_command(kTofpilot, args, scratch_.path());
  }
};

TEST_F(BridgeCli, HelpExplainsTheCommand) {
  const auto r = run("bridge --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--config"), std::string::npos);
  EXPECT_NE(r.out.find("Deadman"), std::string::npos);
  EXPECT_NE(r.out.find("docs/bridge.md"), std::string::npos);
}

TEST_F(BridgeCli, ABadConfigIsAUsageError) {
  const auto path = scratch_.write("cf.yaml", "drones: [{id: 1, uri: 'radio://0/300'}]\n");
  const auto r = run("bridge --config " + path.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("drones[0].uri: link URI 'radio://0/300': channel '300' is not 0-125"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(run("bridge --config /no/such.yaml").exit_code, 2);
}

TEST_F(BridgeCli, AMissingRadioIsAClearRuntimeError) {
  // No Crazyradio on a CI machine (if one is plugged in here, the test says so and skips).
  const auto path =
      scratch_.write("cf.yaml", "drones: [{id: 1, uri: 'radio://3/80/2M/E7E7E7E7E7'}]\n");
  const auto r = run("bridge --config " + path.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("radio://3/80/2M/E7E7E7E7E7"), std::string::npos) << r.err;
  const bool clear = r.err.find("no Crazyradio PA found") != std::string::npos ||
                     r.err.find("Crazyradio PA(s) found") != std::string::npos ||
                     r.err.find("libusb: cannot start") != std::string::npos;
  EXPECT_TRUE(clear) << r.err;
}

}  // namespace
}  // namespace tofpilot
