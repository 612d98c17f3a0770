// SPDX-License-Identifier: Apache-2.0
// A bare Fast DDS ping-pong (generated types and the vendor API directly, same QoS and loopback
// transport as the layer) for `tofpilot bench dds`: the baseline the layer's overhead is
// measured against. Declared without vendor types; implemented in fastdds_backend.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tofpilot::dds::raw {

/// Round-trip times (us) of `samples` DepthFrame -> Command exchanges after `warmup`;
/// `*lost` counts pings without an answer within 500 ms.
std::vector<double> fastdds_ping(std::uint32_t domain, std::size_t warmup, std::size_t samples,
                                 std::size_t* lost);

/// Answers every DepthFrame with a Command until a frame for drone 0xFFFF (at most 120 s).
int fastdds_pong(std::uint32_t domain);

/// The Cyclone DDS XML the layer uses for NetworkScope::kLocalhost, so raw tools (ddsperf)
/// can be measured under exactly the same configuration (CYCLONEDDS_URI).
const char* cyclone_loopback_config() noexcept;

}  // namespace tofpilot::dds::raw
