// SPDX-License-Identifier: Apache-2.0
// The IDL files are the contract; message_fields.hpp lists the same fields for the neutral
// structs and both vendor converters. This test parses every IDL struct and requires the same
// fields, in the same order, with the same types, array sizes and key.
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/idl/topics.hpp"

namespace tofpilot::idl {
namespace {

struct Field {
  std::string type;
  std::string name;
  int size = 0;  // 0 = scalar
  bool operator==(const Field&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Field& f) {
  return os << f.type << " " << f.name << (f.size ? "[" + std::to_string(f.size) + "]" : "");
}

template <typename T>
std::string idl_type() {
  if constexpr (std::is_same_v<T, bool>) return "boolean";
  if constexpr (std::is_same_v<T, float>) return "float";
  if constexpr (std::is_same_v<T, double>) return "double";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "uint8";
  if constexpr (std::is_same_v<T, std::int8_t>) return "int8";
  if constexpr (std::is_same_v<T, std::uint16_t>) return "uint16";
  if constexpr (std::is_same_v<T, std::int16_t>) return "int16";
  if constexpr (std::is_same_v<T, std::uint32_t>) return "uint32";
  if constexpr (std::is_same_v<T, std::int32_t>) return "int32";
  if constexpr (std::is_same_v<T, std::uint64_t>) return "uint64";
  if constexpr (std::is_same_v<T, std::int64_t>) return "int64";
  return "?";
}

#define TOFPILOT_LIST_FIELD(type, name) out.push_back({idl_type<type>(), #name, 0});
#define TOFPILOT_LIST_ENUM(type, name) out.push_back({"uint8", #name, 0});
#define TOFPILOT_LIST_ARRAY(type, name, size) out.push_back({idl_type<type>(), #name, size});
#define TOFPILOT_LIST(Name, snake, FIELDS)                               \
  std::vector<Field> listed_##snake() {                                  \
    std::vector<Field> out;                                              \
    FIELDS(TOFPILOT_LIST_FIELD, TOFPILOT_LIST_ENUM, TOFPILOT_LIST_ARRAY) \
    return out;                                                          \
  }
TOFPILOT_MESSAGES(TOFPILOT_LIST)

struct Parsed {
  std::string struct_name;
  bool final_annotation = false;
  std::string key;
  std::vector<Field> fields;
};

Parsed parse_idl(const std::string& file) {
  std::ifstream in(std::string(TOFPILOT_SOURCE_DIR) + "/idl/tofpilot/msg/" + file);
  EXPECT_TRUE(in) << file;
  std::stringstream buf;
  buf << in.rdbuf();
  std::string text = std::regex_replace(buf.str(), std::regex("//[^\n]*"), "");
  Parsed p;
  std::smatch m;
  EXPECT_TRUE(
      std::regex_search(text, m, std::regex(R"(module\s+tofpilot\s*\{\s*module\s+msg\s*\{)")))
      << file << ": types must live in module tofpilot::msg";
  if (std::regex_search(text, m, std::regex(R"((@final)?\s*struct\s+(\w+)\s*\{([^}]*)\})"))) {
    p.final_annotation = m[1].matched;
    p.struct_name = m[2];
    const std::string body = m[3];
    const std::regex member(R"((@key\s+)?(\w+)\s+(\w+)\s*(\[\s*(\d+)\s*\])?\s*;)");
    for (auto it = std::sregex_iterator(body.begin(), body.end(), member);
         it != std::sregex_iterator(); ++it) {
      const auto& f = *it;
      if (f[1].matched) p.key = f[3];
      p.fields.push_back({f[2], f[3], f[5].matched ? std::stoi(f[5]) : 0});
    }
  }
  return p;
}

#define TOFPILOT_CHECK(Name, snake, FIELDS)                                                    \
  TEST(IdlFieldsTest, Name##MatchesItsIdl) {                                                   \
    const Parsed p = parse_idl(#snake ".idl");                                                 \
    EXPECT_EQ(p.struct_name, #Name);                                                           \
    EXPECT_TRUE(p.final_annotation) << "cross-vendor rule: @final";                            \
    EXPECT_EQ(p.key, "drone_id") << "every topic is keyed by drone_id";                        \
    EXPECT_EQ(p.fields, listed_##snake());                                                     \
    EXPECT_EQ(std::string(topic_of(MessageKind::k##Name).type_name), "tofpilot::msg::" #Name); \
  }
TOFPILOT_MESSAGES(TOFPILOT_CHECK)

}  // namespace
}  // namespace tofpilot::idl

namespace tofpilot::idl {
namespace {

TEST(TopicTableDocTest, DocsListEveryTopicWithItsTypeAndQos) {
  std::ifstream in(std::string(TOFPILOT_SOURCE_DIR) + "/docs/topics.md");
  ASSERT_TRUE(in);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string doc = buf.str();
  for (const TopicInfo& t : kTopics) {
    const std::string row = "| `" + std::string(t.name) + "` | `" + std::string(t.type_name) +
                            "` | " + std::string(to_string(t.qos)) + " |";
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/topics.md lacks: " << row;
  }
}

}  // namespace
}  // namespace tofpilot::idl
