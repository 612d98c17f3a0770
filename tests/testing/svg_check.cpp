// SPDX-License-Identifier: Apache-2.0
#include "testing/svg_check.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <vector>

namespace tofpilot::testing {
namespace {

// A small XML well-formedness checker: balanced tags, one root, quoted and unique attributes,
// no raw '<' or stray '&' in text or attribute values, comments, CDATA and processing
// instructions. Enough to catch what a string-building SVG writer gets wrong.

bool is_name_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_' || c == ':';
}
bool is_name_char(char c) {
  return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) != 0 || c == '-' ||
         c == '.';
}
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/// Length of the entity reference at doc[i] == '&', or 0 when it is not a valid one.
std::size_t entity_length(std::string_view doc, std::size_t i) {
  const std::size_t semi = doc.find(';', i);
  if (semi == std::string_view::npos || semi - i > 12) return 0;
  const std::string_view name = doc.substr(i + 1, semi - i - 1);
  static const std::set<std::string_view> kNamed{"lt", "gt", "amp", "quot", "apos"};
  if (kNamed.count(name) != 0) return semi - i + 1;
  if (name.size() >= 2 && name[0] == '#') {
    const bool hex = name[1] == 'x';
    const std::string_view digits = name.substr(hex ? 2 : 1);
    if (digits.empty()) return 0;
    for (const char c : digits) {
      if (hex ? std::isxdigit(static_cast<unsigned char>(c)) == 0
              : std::isdigit(static_cast<unsigned char>(c)) == 0) {
        return 0;
      }
    }
    return semi - i + 1;
  }
  return 0;
}

/// "" when `doc` is well-formed, else the first problem and its offset.

}  // namespace

std::string xml_problem(std::string_view doc) {
  std::vector<std::string> open;
  bool root_seen = false;
  std::size_t i = 0;
  const auto fail = [&](const std::string& what) {
    return what + " at offset " + std::to_string(i);
  };
  const auto starts = [&](std::size_t at, std::string_view s) {
    return doc.substr(at, s.size()) == s;
  };
  const auto read_name = [&](std::size_t& j) {
    const std::size_t begin = j;
    if (j < doc.size() && is_name_start(doc[j])) {
      while (j < doc.size() && is_name_char(doc[j])) ++j;
    }
    return std::string(doc.substr(begin, j - begin));
  };
  const auto skip_space = [&](std::size_t& j) {
    const std::size_t begin = j;
    while (j < doc.size() && is_space(doc[j])) ++j;
    return j > begin;
  };
  while (i < doc.size()) {
    const char c = doc[i];
    if (c != '<') {
      if (open.empty() && !is_space(c)) return fail("text outside the root element");
      if (c == '&') {
        const std::size_t n = entity_length(doc, i);
        if (n == 0) return fail("bad entity in text");
        i += n;
      } else {
        ++i;
      }
      continue;
    }
    if (starts(i, "<!--")) {
      const std::size_t end = doc.find("-->", i + 4);
      if (end == std::string_view::npos) return fail("unterminated comment");
      i = end + 3;
      continue;
    }
    if (starts(i, "<![CDATA[")) {
      if (open.empty()) return fail("CDATA outside the root element");
      const std::size_t end = doc.find("]]>", i);
      if (end == std::string_view::npos) return fail("unterminated CDATA");
      i = end + 3;
      continue;
    }
    if (starts(i, "<?")) {
      if (starts(i, "<?xml ") && i != 0) return fail("XML declaration not at the start");
      const std::size_t end = doc.find("?>", i);
      if (end == std::string_view::npos) return fail("unterminated processing instruction");
      i = end + 2;
      continue;
    }
    if (starts(i, "<!")) return fail("unexpected declaration");
    std::size_t j = i + 1;
    if (starts(i, "</")) {
      ++j;
      const std::string name = read_name(j);
      skip_space(j);
      if (j >= doc.size() || doc[j] != '>') return fail("bad end tag");
      if (open.empty() || open.back() != name) return fail("mismatched </" + name + ">");
      open.pop_back();
      i = j + 1;
      continue;
    }
    const std::string name = read_name(j);
    if (name.empty()) return fail("bad tag name");
    if (open.empty()) {
      if (root_seen) return fail("second root element");
      root_seen = true;
    }
    std::set<std::string> attributes;
    bool self_closing = false;
    while (true) {
      const bool spaced = skip_space(j);
      if (j >= doc.size()) return fail("unterminated tag <" + name);
      if (doc[j] == '>') {
        ++j;
        break;
      }
      if (starts(j, "/>")) {
        j += 2;
        self_closing = true;
        break;
      }
      if (!spaced) return fail("attribute without a space before it in <" + name);
      const std::string attr = read_name(j);
      if (attr.empty()) return fail("bad attribute name in <" + name);
      if (!attributes.insert(attr).second) return fail("duplicate attribute " + attr);
      skip_space(j);
      if (j >= doc.size() || doc[j] != '=') return fail("attribute without a value: " + attr);
      ++j;
      skip_space(j);
      if (j >= doc.size() || (doc[j] != '"' && doc[j] != '\'')) return fail("unquoted " + attr);
      const char quote = doc[j++];
      while (j < doc.size() && doc[j] != quote) {
        if (doc[j] == '<') return fail("'<' in attribute " + attr);
        if (doc[j] == '&') {
          const std::size_t n = entity_length(doc, j);
          if (n == 0) return fail("bad entity in attribute " + attr);
          j += n;
        } else {
          ++j;
        }
      }
      if (j >= doc.size()) return fail("unterminated attribute " + attr);
      ++j;
    }
    if (!self_closing) open.push_back(name);
    i = j;
  }
  if (!open.empty()) return fail("unclosed <" + open.back() + ">");
  if (!root_seen) return fail("no root element");
  return "";
}

std::size_t count(std::string_view haystack, std::string_view needle) {
  std::size_t n = 0;
  for (std::size_t at = haystack.find(needle); at != std::string_view::npos;
       at = haystack.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

double attribute_after(std::string_view doc, std::size_t from, std::string_view name) {
  const std::string key = " " + std::string(name) + "=\"";
  const std::size_t at = doc.find(key, from);
  if (at == std::string_view::npos) return std::nan("");
  return std::strtod(std::string(doc.substr(at + key.size(), 20)).c_str(), nullptr);
}

void maybe_save(const std::string& name, const std::string& svg) {
  if (const char* dir = std::getenv("TOFPILOT_PLOT_DIR")) {
    std::ofstream(std::string(dir) + "/" + name + ".svg") << svg;
  }
}

}  // namespace tofpilot::testing
