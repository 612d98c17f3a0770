// SPDX-License-Identifier: Apache-2.0
// Furnished rooms drawn at random: the rooms a policy was never tuned on. `room:<seed>` names
// one wherever a world name is taken (`sim run --world room:17`).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "tofpilot/world/world.hpp"

namespace tofpilot::world {

/// What a generated room may hold. Each seed picks at least two of them, and every room has
/// glass, black and metal somewhere (docs/world-format.md, "Generated rooms").
enum class RoomFeature : std::uint8_t {
  kAisles,    ///< parallel shelves (brown or black), 0.9-1.5 m apart
  kPoles,     ///< thin chromed poles and floor lamps on black bases
  kCorridor,  ///< an inner wall along one side, 1.0-1.4 m from it, with doorways
  kClutter,   ///< tables on metal legs, chairs, black bins, boxes, glass panels
};
inline constexpr std::uint8_t kRoomFeatureCount = 4;

/// The room of `seed`: walls (with a glass or black stretch), the features it drew, 12
/// spawns at least 0.8 m from everything. The same seed gives the same room on every
/// platform (its own generator, no std distributions).
[[nodiscard]] World generate_room(std::uint64_t seed);
/// Whether generate_room(seed) holds `feature`.
[[nodiscard]] bool room_has(std::uint64_t seed, RoomFeature feature) noexcept;

/// "room:<seed>" -> the seed (decimal, no sign); nullopt for anything else.
[[nodiscard]] std::optional<std::uint64_t> parse_room_name(std::string_view name) noexcept;

}  // namespace tofpilot::world
