// SPDX-License-Identifier: Apache-2.0
#include "message_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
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
  const std::string text = node.Scalar();
  const auto bad = [&](const std::string& why) {
    return MessageInputError("field '" + field + "': '" + text + "' " + why);
  };
  if constexpr (std::is_same_v<T, bool>) {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      throw bad("is not true or false");
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) throw bad("is not a number");
    // A sample's floats are finite (docs/topics.md#validation); 1e300 in a float is +inf too.
    if (!std::isfinite(v) || std::abs(v) > static_cast<double>(std::numeric_limits<T>::max())) {
      throw bad("is not a finite number in range");
    }
    return static_cast<T>(v);
  } else {
    // Decimal digits only, parsed at the field's own width: no wrap-around of 300 into a
    // uint8 or of -1 into a uint64, no octal or hex surprises.
    const char* first = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
    const char* last = text.data() + text.size();
    T v{};
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec == std::errc::result_out_of_range) {
      throw bad("is out of range (" + std::to_string(std::numeric_limits<T>::min()) + ".." +
                std::to_string(std::numeric_limits<T>::max()) + ")");
    }
    if (ec != std::errc() || ptr != last || first == last) throw bad("is not a whole number");
    return v;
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
  } else if constexpr (std::is_unsigned_v<T>) {
    return static_cast<std::uint64_t>(v);  // a uint64 stamp past INT64_MAX stays positive
  } else {
    return static_cast<std::int64_t>(v);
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
    const YAML::Node root = parse(text, #Name);                                                    \
    std::set<std::string> seen;                                                                    \
    for (const auto& kv : root) {                                                                  \
      const std::string key = kv.first.as<std::string>();                                          \
      if (!seen.insert(key).second) {                                                              \
        throw MessageInputError("field '" + key + "' is given twice");                             \
      }                                                                                            \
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
