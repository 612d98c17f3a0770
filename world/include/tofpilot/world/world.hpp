// SPDX-License-Identifier: Apache-2.0
// A floor-plan world: static obstacles extruded between two heights, people who walk, spawn
// poses and named regions. The YAML form is documented in docs/world-format.md.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tofpilot/host/error.hpp"
#include "tofpilot/world/geometry.hpp"

namespace tofpilot::world {

/// Surface classes the ToF emulation distinguishes (vl53l5cx.md sections 4 and 5).
enum class Material : std::uint8_t {
  kWhite,  ///< white paint, paper: the best return
  kBrown,  ///< cardboard, wood, fabric, floors: lower reflectivity
  kBlack,  ///< black plastic, dark cloth: weak return, short range
  kMetal,  ///< thin chromed or polished metal: seen only near normal incidence or close
  kGlass,  ///< glass: transparent except near normal incidence
};
inline constexpr std::uint8_t kMaterialCount = 5;
/// "white", "brown", "black", "metal", "glass".
[[nodiscard]] std::string_view to_string(Material m) noexcept;
/// Inverse of to_string; nullopt for an unknown name.
[[nodiscard]] std::optional<Material> parse_material(std::string_view name) noexcept;

/// A static obstacle: a footprint extruded from z_min_m to z_max_m (world heights).
struct Obstacle {
  enum class Kind : std::uint8_t { kPolygon, kCylinder };
  std::string name;  ///< from the file, or "<kind>#<index>"
  Kind kind = Kind::kPolygon;
  /// kPolygon: a simple polygon, counter-clockwise, without the closing vertex. Boxes and
  /// walls in the file are stored as four-vertex polygons.
  std::vector<Vec2> polygon;
  Vec2 center{};          ///< kCylinder
  double radius_m = 0.0;  ///< kCylinder
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  Material material = Material::kBrown;
  int source_line = 0;  ///< 1-based line in the world file (0 = built in code)
};

/// A person: a vertical cylinder that walks along waypoints at a constant speed.
struct Person {
  std::string name;
  double radius_m = 0.2;
  double height_m = 1.75;
  double speed_mps = 1.0;
  Material material = Material::kBrown;
  /// The person starts at waypoints[0] and walks toward each next one in turn.
  std::vector<Vec2> waypoints;
  /// After the last waypoint: walk back to the first and go round again (else stand still).
  bool loop = false;
  double start_delay_s = 0.0;
  /// With loop: pause at waypoints[0] after each round (someone passing through now and then).
  double dwell_s = 0.0;
  /// When set, the person stands at waypoints[0] until a drone's centre comes within this
  /// horizontal distance of waypoints[1] (the spot they step into), then walks once (no loop).
  std::optional<double> trigger_distance_m;
  /// A walking (not triggered) person stops while a flying drone is within this distance in
  /// front of them (people in the paper's meeting room stepped around the drone); 0: never.
  double yield_distance_m = 1.0;
  int source_line = 0;
};

/// Where drone i takes off (drone i uses spawns[i]).
struct Spawn {
  Vec2 position{};
  double yaw_deg = 0.0;
  int source_line = 0;
};

/// A named area, for summaries ("reached region exit").
struct Region {
  std::string name;
  std::vector<Vec2> polygon;  ///< counter-clockwise, without the closing vertex
  int source_line = 0;
};

/// Defaults of `tofpilot sim run` that belong to the experiment the world stages; the
/// command line overrides each.
struct RunDefaults {
  double vmax_mps = 1.0;
  bool steering = true;          ///< false: yaw-rate commands are zeroed (braking tests)
  double cruise_height_m = 0.6;  ///< the core's default height (firmware defaultH)
  double duration_s = 60.0;      ///< flight length limit (the drone lands after it)
  double spawn_jitter_m = 0.0;   ///< seeded uniform offset of each spawn, per axis
  double spawn_yaw_jitter_deg = 0.0;
  /// The room has an absolute positioning system (DroneParams::absolute_positioning).
  bool absolute_positioning = false;
};

struct World {
  std::string name;
  std::string description;
  std::string source;  ///< file the world was loaded from ("" when built in code)
  double floor_z_m = 0.0;
  std::optional<double> ceiling_z_m;  ///< nullopt: open sky
  Material floor_material = Material::kBrown;
  Material ceiling_material = Material::kWhite;
  std::vector<Obstacle> obstacles;
  std::vector<Person> people;
  std::vector<Spawn> spawns;
  std::vector<Region> regions;
  RunDefaults run;

  [[nodiscard]] const Region* find_region(std::string_view name) const noexcept;
  /// Bounding box of every obstacle, spawn, region and waypoint (for plots and the index).
  [[nodiscard]] Aabb extent() const noexcept;
};

/// A world that cannot be loaded. what() reads "<file>:<line>: <field>: <problem>".
class WorldError : public Error {
 public:
  WorldError(std::string file, int line, std::string field, const std::string& problem);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
};

/// Parses a world from YAML text; `source_name` names it in errors. Throws WorldError.
[[nodiscard]] World parse_world(std::string_view yaml_text, const std::string& source_name);
/// Loads a world file. Throws WorldError (also for a missing or unreadable file).
[[nodiscard]] World load_world_file(const std::string& path);
/// `name_or_path` is a bundled world's name ("maze") or a path to a .yaml file.
[[nodiscard]] World load_world(const std::string& name_or_path);
/// Names of the bundled worlds in world/worlds/, sorted.
[[nodiscard]] std::vector<std::string> bundled_world_names();
/// Directory holding the bundled worlds (TOFPILOT_SIM_WORLDS_DIR overrides it).
[[nodiscard]] std::string bundled_worlds_dir();

}  // namespace tofpilot::world
