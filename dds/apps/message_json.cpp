// SPDX-License-Identifier: Apache-2.0
#include "message_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <type_traits>

#include <yaml-cpp/yaml.h>

namespace tofpilot::dds::cli {
namespace {

template <typename E>
E enum_from(const YAML::Node& node, const std::string& field) {
  const std::string text = node.as<std::string>();
  for (std::uint8_t v = 0; v < idl::enum_count<E>(); ++v) {
    if (idl::to_string(static_cast<E>(v)) == text) return static_cast<E>(v);
  }
  // A number is accepted too (and checked by validation downstream).
  try {
    const int v = node.as<int>();
    if (v >= 0 && v <= 255) return static_cast<E>(v);
  } catch (const YAML::Exception&) {
  }
  std::string names;
  for (std::uint8_t v = 0; v < idl::enum_count<E>(); ++v) {
    names += (v ? ", " : "") + std::string(idl::to_string(static_cast<E>(v)));
  }
  throw MessageInputError("field '" + field + "': unknown value '" + text + "' (one of: " + names +
                          ")");
}

template <typename T>
T scalar_from(const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) throw MessageInputError("field '" + field + "': expected a single value");
  try {
    if constexpr (std::is_same_v<T, bool>) {
      return node.as<bool>();
    } else if constexpr (std::is_floating_point_v<T>) {
      return node.as<T>();
    } else {
      // Parse wide, then range-check: yaml-cpp would wrap 300 into a uint8.
      const long long v = node.as<long long>();
      if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          v > static_cast<long long>(std::numeric_limits<T>::max())) {
        throw MessageInputError("field '" + field + "': " + std::to_string(v) + " is out of range");
      }
      return static_cast<T>(v);
    }
  } catch (const YAML::Exception&) {
    throw MessageInputError("field '" + field + "': '" + node.as<std::string>() +
                            "' is not a valid value");
  }
}

template <typename T>
nlohmann::ordered_json json_of(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    // Shortest text that reads back to the same float (0.3, not 0.30000001192092896).
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::strtod(std::string(buf, res.ptr).c_str(), nullptr);
  } else if constexpr (std::is_same_v<T, bool>) {
    return v;
  } else {
    return static_cast<long long>(v);
  }
}

YAML::Node parse(const std::string& text, const char* type) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw MessageInputError(std::string("cannot parse the ") + type +
                            " as YAML or JSON: " + e.what());
  }
  if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    throw MessageInputError(std::string("a ") + type + " is a map of fields, e.g. '{drone_id: 1}'");
  }
  return root;
}

}  // namespace

#define TOFPILOT_TOJ_FIELD(type, name) j[#name] = json_of(m.name);
#define TOFPILOT_TOJ_ENUM(type, name) j[#name] = std::string(idl::to_string(m.name));
#define TOFPILOT_TOJ_ARRAY(type, name, size)             \
  {                                                      \
    auto a = nlohmann::ordered_json::array();            \
    for (const auto v : m.name) a.push_back(json_of(v)); \
    j[#name] = a;                                        \
  }
#define TOFPILOT_FROM_FIELD(type, name)        \
  if (key == #name) {                          \
    out->name = scalar_from<type>(value, key); \
    continue;                                  \
  }
#define TOFPILOT_FROM_ENUM(type, name)            \
  if (key == #name) {                             \
    out->name = enum_from<idl::type>(value, key); \
    continue;                                     \
  }
#define TOFPILOT_FROM_ARRAY(type, name, count)                                                   \
  if (key == #name) {                                                                            \
    if (value.IsScalar()) { /* one value fills the array */                                      \
      out->name.fill(scalar_from<type>(value, key));                                             \
      continue;                                                                                  \
    }                                                                                            \
    if (!value.IsSequence() || value.size() != count) {                                          \
      throw MessageInputError("field '" + key +                                                  \
                              "': expected a list of " #count " values (or one value for all)"); \
    }                                                                                            \
    for (std::size_t i = 0; i < count; ++i) out->name[i] = scalar_from<type>(value[i], key);     \
    continue;                                                                                    \
  }
#define TOFPILOT_NAME_FIELD(type, name) names += std::string(names.empty() ? "" : ", ") + #name;
#define TOFPILOT_NAME_ARRAY(type, name, size) TOFPILOT_NAME_FIELD(type, name)
#define TOFPILOT_JSON_DEF(Name, snake, FIELDS)                                                     \
  nlohmann::ordered_json to_json(const idl::Name& m) {                                             \
    nlohmann::ordered_json j;                                                                      \
    FIELDS(TOFPILOT_TOJ_FIELD, TOFPILOT_TOJ_ENUM, TOFPILOT_TOJ_ARRAY)                              \
    return j;                                                                                      \
  }                                                                                                \
  void from_text(const std::string& text, idl::Name* out) {                                        \
    *out = idl::Name{};                                                                            \
    const YAML::Node root = parse(text, #Name);                                                    \
    for (const auto& kv : root) {                                                                  \
      const std::string key = kv.first.as<std::string>();                                          \
      const YAML::Node value = kv.second;                                                          \
      FIELDS(TOFPILOT_FROM_FIELD, TOFPILOT_FROM_ENUM, TOFPILOT_FROM_ARRAY)                         \
      std::string names;                                                                           \
      FIELDS(TOFPILOT_NAME_FIELD, TOFPILOT_NAME_FIELD, TOFPILOT_NAME_ARRAY)                        \
      throw MessageInputError("unknown field '" + key + "' in " #Name " (fields: " + names + ")"); \
    }                                                                                              \
  }
TOFPILOT_MESSAGES(TOFPILOT_JSON_DEF)

std::string to_text(const nlohmann::ordered_json& j) {
  std::ostringstream os;
  for (auto it = j.begin(); it != j.end(); ++it) {
    os << it.key() << ": " << it.value().dump() << "\n";
  }
  return os.str();
}

}  // namespace tofpilot::dds::cli
