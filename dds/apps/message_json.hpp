// SPDX-License-Identifier: Apache-2.0
// Messages as JSON (for `topic echo --json`, and the YAML-ish default output) and from YAML or
// JSON text (for `topic pub`), generated from the one field list. Host only.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "tofpilot/host/error.hpp"
#include "tofpilot/idl/messages.hpp"
#include "tofpilot/idl/topics.hpp"

namespace tofpilot::dds::cli {

/// A message could not be built from user input; the text names the field and the problem.
class MessageInputError : public Error {
 public:
  using Error::Error;
};

#define TOFPILOT_JSON_DECL(Name, snake, FIELDS)                                 \
  [[nodiscard]] nlohmann::ordered_json to_json(const idl::Name& m);             \
  /** Fields not given keep *out's values; unknown or repeated fields, wrong    \
      types, out-of-range or non-finite values, wrong array lengths and unknown \
      enum names throw MessageInputError. */                                    \
  void from_text(const std::string& yaml_or_json, idl::Name* out);
TOFPILOT_MESSAGES(TOFPILOT_JSON_DECL)
#undef TOFPILOT_JSON_DECL

/// Calls `fn.template operator()<Msg>()` with the message type of `kind`.
template <typename Fn>
decltype(auto) with_message_type(idl::MessageKind kind, Fn&& fn) {
  switch (kind) {
    case idl::MessageKind::kDepthFrame: return fn.template operator()<idl::DepthFrame>();
    case idl::MessageKind::kDroneState: return fn.template operator()<idl::DroneState>();
    case idl::MessageKind::kCommand: return fn.template operator()<idl::Command>();
    case idl::MessageKind::kAvoidanceDecision:
      return fn.template operator()<idl::AvoidanceDecision>();
    case idl::MessageKind::kLinkStatus: return fn.template operator()<idl::LinkStatus>();
    case idl::MessageKind::kSimClock: return fn.template operator()<idl::SimClock>();
  }
  return fn.template operator()<idl::DepthFrame>();
}

/// A compact, human-readable multi-line rendering ("field: value" lines, arrays on one line).
[[nodiscard]] std::string to_text(const nlohmann::ordered_json& j);

}  // namespace tofpilot::dds::cli
