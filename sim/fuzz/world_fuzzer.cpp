// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes as a world file. The loader must return a world or throw
// WorldError (never crash, never another exception); an accepted world must hold the
// loader's promises, compile into a Scene, answer ray casts and fly one simulated second.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "tofpilot/sim/paper_controller.hpp"
#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/scene.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tofpilot::sim;
  const std::string text(reinterpret_cast<const char*>(data), size);
  World world;
  try {
    world = parse_world(text, "fuzz.yaml");
  } catch (const WorldError& e) {
    check(std::string(e.what()).rfind("fuzz.yaml:", 0) == 0);  // names the file first
    return 0;
  }
  check(!world.spawns.empty());
  for (const Obstacle& o : world.obstacles) {
    check(o.z_min_m < o.z_max_m);
    if (o.kind == Obstacle::Kind::kPolygon) {
      check(o.polygon.size() >= 3);
      check(signed_area(o.polygon) > 0.0);  // stored counter-clockwise
      check(!polygon_self_intersects(o.polygon));
    } else {
      check(o.radius_m > 0.0);
    }
  }
  for (const Person& p : world.people) check(p.waypoints.size() >= 2 && p.speed_mps > 0.0);

  const Scene scene(world);
  const Vec2 at = world.spawns.front().position;
  for (int k = 0; k < 16; ++k) {
    const double a = k * 0.4;
    const Vec3 dir{std::cos(a) * 0.9, std::sin(a) * 0.9, k % 2 ? 0.43589 : -0.43589};
    const RayHit hit = scene.cast({at.x, at.y, world.floor_z_m + 0.5}, dir, 4.0, {});
    check(hit.kind == TargetKind::kNone || (hit.range_m > 0.0 && hit.range_m <= 4.0));
  }

  // One simulated second with the paper policy: the engine must cope with whatever the loader
  // accepted (spawn counts, people, regions).
  RunOptions options;
  options.duration_s = 1.0;
  options.landing_margin_s = 0.0;
  options.drones = static_cast<int>(std::min<std::size_t>(world.spawns.size(), 3));
  const RunResult result = run_paper_flight(world, options);
  check(result.summaries.size() == static_cast<std::size_t>(options.drones));
  for (const FlightSummary& s : result.summaries) check(std::isfinite(s.distance_m));
  return 0;
}
