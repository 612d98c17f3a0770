// SPDX-License-Identifier: Apache-2.0
// The per-frame path must not touch the heap: counted over every dataset frame and over
// synthetic worst cases (full frame, checkerboard, 4x4).
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "testing/alloc_counter.hpp"

#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/onboard/supervisor.hpp"

namespace tofpilot::onboard {
namespace {

TEST(CoreNoAllocTest, CounterSeesAllocations) {
  // GIVEN the counter, WHEN something allocates, THEN it is seen (guards the guard)
  // (through a volatile pointer, so the compiler cannot elide the new/delete pair)
  static int* volatile sink = nullptr;
  static void* volatile raw = nullptr;
  testing::AllocationScope scope;
  sink = new int(3);
  const std::size_t after_new = scope.count();
  delete sink;
  raw = std::malloc(16);  // NOLINT(cppcoreguidelines-no-malloc): deliberately raw
  const std::size_t after_malloc = scope.count();
  std::free(raw);  // NOLINT(cppcoreguidelines-no-malloc)
  EXPECT_GE(after_new, 1u);
  EXPECT_GT(after_malloc, after_new);
}

TEST(CoreNoAllocTest, StepDoesNotAllocateOnSyntheticWorstCases) {
  DepthFrame full = DepthFrame::all_invalid();
  for (std::size_t z = 0; z < 64; ++z) full.set_zone(z / 8, z % 8, 300);
  DepthFrame checker = DepthFrame::all_invalid();
  for (std::size_t z = 0; z < 64; z += 2) checker.set_zone(z / 8, z % 8, 700);
  DepthFrame small = DepthFrame::all_invalid(Resolution::k4x4);
  small.set_zone(1, 1, 500);
  small.set_zone(1, 2, 500);
  AvoidanceCore core;
  Supervisor supervisor;
  FrameDecision d{};
  testing::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    core.step(full, &d);
    core.step(checker, &d);
    core.step(small, &d);
    core.step(DepthFrame::all_invalid(), &d);
    (void)supervisor.update(static_cast<std::uint32_t>(i * 67), 3.0f, true, false);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(CoreNoAllocTest, StepDoesNotAllocateOnAnyDatasetFrame) {
  const std::filesystem::path root =
      std::filesystem::path(TOFPILOT_SHARED_DIR) / "datasets/matrix_tof";
  ASSERT_TRUE(std::filesystem::is_directory(root)) << root;
  std::size_t frames = 0;
  AvoidanceCore core;
  FrameDecision d{};
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (e.path().filename() != "state_ToF.csv") continue;
    const auto record = dataset::read_tof_csv(e.path());  // allocates: outside the scope
    core.reset();
    testing::AllocationScope scope;
    for (const auto& f : record) core.step(f.frame, &d);
    ASSERT_EQ(scope.count(), 0u) << e.path();
    frames += record.size();
  }
  EXPECT_EQ(frames, 22605u);
}

}  // namespace
}  // namespace tofpilot::onboard
