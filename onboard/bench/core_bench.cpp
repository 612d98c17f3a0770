// SPDX-License-Identifier: Apache-2.0
// Host cost of the per-frame path over every dataset frame, against the plain reference
// extractor (onboard/test/reference_features) run in the same process as the baseline.
// Prints "ratio ..." lines after the table.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "reference_features.hpp"

#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"

namespace {

using namespace tofpilot::onboard;

// Every record's frames back to back; record starts are kept so state resets stay honest.
struct Dataset {
  std::vector<DepthFrame> frames;
  std::vector<std::size_t> record_starts;
};

const Dataset& dataset() {
  static const Dataset d = [] {
    Dataset out;
    const std::filesystem::path root =
        std::filesystem::path(TOFPILOT_SHARED_DIR) / "datasets/matrix_tof";
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
      if (e.path().filename() == "state_ToF.csv") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      out.record_starts.push_back(out.frames.size());
      for (const auto& fr : tofpilot::dataset::read_tof_csv(f)) out.frames.push_back(fr.frame);
    }
    return out;
  }();
  return d;
}

template <typename StepFn>
void run_frames(benchmark::State& state, StepFn&& step) {
  const Dataset& d = dataset();
  if (d.frames.empty()) {
    state.SkipWithError("no dataset frames under TOFPILOT_SHARED_DIR");
    return;
  }
  std::size_t processed = 0;
  for (auto _ : state) {
    for (const DepthFrame& f : d.frames) step(f);
    processed += d.frames.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(processed));
  state.counters["ns_per_frame"] = benchmark::Counter(
      static_cast<double>(processed), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_CoreStep(benchmark::State& state) {
  AvoidanceCore core;
  FrameDecision out{};
  run_frames(state, [&](const DepthFrame& f) {
    core.step(f, &out);
    benchmark::DoNotOptimize(out);
  });
}
BENCHMARK(BM_CoreStep);

void BM_ReferenceCoreStep(benchmark::State& state) {
  const AvoidanceParams params;
  PaperPolicy policy(params);
  SetpointShaper shaper(params);
  FrameDecision out{};
  run_frames(state, [&](const DepthFrame& f) {
    out.features = tofpilot::testing::reference_extract_features(f, params);
    out.command = policy.decide(out.features);
    out.setpoint = shaper.shape(out.command);
    benchmark::DoNotOptimize(out);
  });
}
BENCHMARK(BM_ReferenceCoreStep);

void BM_ExtractFeatures(benchmark::State& state) {
  const AvoidanceParams params;
  run_frames(state, [&](const DepthFrame& f) {
    auto features = extract_features(f, params);
    benchmark::DoNotOptimize(features);
  });
}
BENCHMARK(BM_ExtractFeatures);

void BM_ReferenceExtractFeatures(benchmark::State& state) {
  const AvoidanceParams params;
  run_frames(state, [&](const DepthFrame& f) {
    auto features = tofpilot::testing::reference_extract_features(f, params);
    benchmark::DoNotOptimize(features);
  });
}
BENCHMARK(BM_ReferenceExtractFeatures);

void BM_OccupancyMask(benchmark::State& state) {
  run_frames(state, [&](const DepthFrame& f) {
    auto mask = occupancy_mask(f, 2000);
    benchmark::DoNotOptimize(mask);
  });
}
BENCHMARK(BM_OccupancyMask);

// Collects ns/frame per benchmark and prints baseline ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && !r.error_occurred && !dataset().frames.empty()) {
        ns_per_frame_[r.benchmark_name()] =
            r.GetAdjustedRealTime() / static_cast<double>(dataset().frames.size());
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto ratio = [&](const char* ours, const char* base) {
      const auto a = ns_per_frame_.find(ours);
      const auto b = ns_per_frame_.find(base);
      if (a == ns_per_frame_.end() || b == ns_per_frame_.end() || a->second <= 0) return;
      std::printf("ratio %s: %.1f ns/frame vs %s %.1f ns/frame = %.2fx faster (%zu frames)\n", ours,
                  a->second, base, b->second, b->second / a->second, dataset().frames.size());
    };
    ratio("BM_CoreStep", "BM_ReferenceCoreStep");
    ratio("BM_ExtractFeatures", "BM_ReferenceExtractFeatures");
  }

 private:
  std::map<std::string, double> ns_per_frame_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
