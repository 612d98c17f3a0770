// SPDX-License-Identifier: Apache-2.0
// `tofpilot topic` as a user runs it, across vendors. The test binary runs inside
// tools/netns-run, so the processes it starts share a loopback-only namespace.
#include <cstdint>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace {

const std::string kTofpilot = std::string(TOFPILOT_BIN_DIR) + "/tofpilot";

struct Result {
  int exit_code;
  std::string output;
};

// Runs a command, capturing stdout and stderr.
Result run(const std::string& args) {
  FILE* p = popen((kTofpilot + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

struct Pair {
  const char* pub;
  const char* echo;
};

class TopicCliTest : public ::testing::TestWithParam<Pair> {};

TEST_P(TopicCliTest, PubOnOneVendorIsEchoedOnTheOther) {
  const auto [pub_vendor, echo_vendor] = GetParam();
  const std::string domain =
      std::to_string(60 + (pub_vendor[0] == 'c') * 2 + (echo_vendor[0] == 'c'));
  // The echo runs first and exits after its first sample; pub waits for its reader to match.
  FILE* echo = popen((kTofpilot + " topic echo tofpilot/command --once --json --timeout 20 --dds " +
                      echo_vendor + " --domain " + domain + " 2>&1")
                         .c_str(),
                     "r");
  ASSERT_NE(echo, nullptr);
  const Result pub =
      run("topic pub tofpilot/command '{mode: velocity, vx_mps: 0.3, z_m: 0.5, "
          "stamp_ns: 18446744073709551615}' "
          "--drone 7 --times 30 --rate 20 --wait-matching 15 --dds " +
          std::string(pub_vendor) + " --domain " + domain);
  EXPECT_EQ(pub.exit_code, 0) << pub.output;
  std::string line;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, echo) != nullptr) line += buf;
  const int status = pclose(echo);
  ASSERT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << line;
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["drone_id"], 7);
  EXPECT_EQ(j["mode"], "velocity");
  EXPECT_DOUBLE_EQ(j["vx_mps"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(j["z_m"].get<double>(), 0.5);
  // The whole uint64 range (regression: every uint64 was refused, the max printed as -1), and
  // a tool's commands say they come from a tool (docs/topics.md: source 3) unless told.
  EXPECT_EQ(j["stamp_ns"].get<std::uint64_t>(), 18446744073709551615ULL);
  EXPECT_EQ(j["source_id"], 3);
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairs, TopicCliTest,
                         ::testing::Values(Pair{"fastdds", "fastdds"}, Pair{"fastdds", "cyclone"},
                                           Pair{"cyclone", "fastdds"}, Pair{"cyclone", "cyclone"}),
                         [](const ::testing::TestParamInfo<Pair>& param_info) {
                           return std::string(param_info.param.pub) + "_to_" +
                                  param_info.param.echo;
                         });

TEST_P(TopicCliTest, ListShowsTheOtherVendorsEndpointsWithTheirVendor) {
  const auto [pub_vendor, list_vendor] = GetParam();
  const std::string domain =
      std::to_string(70 + (pub_vendor[0] == 'c') * 2 + (list_vendor[0] == 'c'));
  // A publisher that stays up for ~8 s (2 s waiting for a reader that never comes, then 120
  // samples at 20 Hz) while list runs its 4 s of discovery (cross-vendor discovery on
  // loopback was seen to take up to 3 s).
  FILE* pub = popen(
      (kTofpilot + " topic pub tofpilot/link '{quality_pct: 80}' --times 120 --rate 20 --dds " +
       pub_vendor + " --domain " + domain + " > /dev/null 2>&1")
          .c_str(),
      "r");
  ASSERT_NE(pub, nullptr);
  const Result list =
      run("topic list --wait 4 --dds " + std::string(list_vendor) + " --domain " + domain);
  pclose(pub);
  EXPECT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find("tofpilot/link [tofpilot::msg::LinkStatus]  1 writer (" +
                             std::string(pub_vendor) + ")"),
            std::string::npos)
      << list.output;
}

TEST(TopicCliErrorsTest, BadInputIsRejectedWithTheFieldNamed) {
  Result r = run("topic pub tofpilot/command '{mode: fly}' --once");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("field 'mode': unknown value 'fly'"), std::string::npos) << r.output;
  r = run("topic pub tofpilot/command '{vxmps: 1}' --once");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown field 'vxmps'"), std::string::npos) << r.output;
  r = run("topic pub tofpilot/link '{quality_pct: 300}' --once");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
  r = run("topic pub tofpilot/depth '{resolution: 6}' --once");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("bad_resolution"), std::string::npos) << r.output;
  r = run("topic echo tofpilot/nope --once");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown topic 'tofpilot/nope'"), std::string::npos) << r.output;
}

TEST(TopicCliErrorsTest, PubRefusesWhatItUsedToReinterpret) {
  // Each of these was accepted and silently meant something else (issue 14). Exit 2, nothing
  // published: --wait-matching 0 would otherwise publish at once.
  for (const char* args : {"-r 0", "-r -5", "-r nan", "-r inf", "-t -1", "-t 0", "-t 1.5",
                           "--drone -1", "--drone 65536", "--wait-matching nan"}) {
    const Result r =
        run(std::string("topic pub tofpilot/command '{mode: land}' --wait-matching 0 ") + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(r.output.find("publishing #"), std::string::npos) << args << ": " << r.output;
  }
  for (const char* values :
       {"{seq: 1, seq: 2}",                  // a repeated key
        "{stamp_ns: -1}",                    // negative into a uint64
        "{stamp_ns: 18446744073709551616}",  // one past the max
        "{seq: 010x}", "{z_m: 1e300}", "{z_m: .nan}", "{vx_mps: .inf}", "{drone_id: 1.5}"}) {
    const Result r =
        run(std::string("topic pub tofpilot/command '") + values + "' --wait-matching 0 --once");
    EXPECT_EQ(r.exit_code, 2) << values << ": " << r.output;
    EXPECT_EQ(r.output.find("publishing #"), std::string::npos) << values << ": " << r.output;
  }
}

TEST(TopicCliErrorsTest, EchoTimesOutWhenNothingIsPublished) {
  const Result r = run("topic echo tofpilot/state --timeout 1 --domain 77");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("nothing on 'tofpilot/state' within 1 s"), std::string::npos) << r.output;
}

}  // namespace
