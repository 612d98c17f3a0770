// SPDX-License-Identifier: Apache-2.0
// Checks on the SVG our plots write: XML well-formedness, counting, attribute values, and a
// copy to $TOFPILOT_PLOT_DIR for a look by eye.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace tofpilot::testing {

/// "" for a well-formed XML document, else what is wrong and where: balanced tags, one root,
/// quoted and unique attributes, no raw '<' or stray '&' in text or attribute values,
/// comments, CDATA and processing instructions. Enough to catch what a string-building SVG
/// writer gets wrong.
[[nodiscard]] std::string xml_problem(std::string_view doc);
/// Occurrences of `needle` in `haystack` (not overlapping).
[[nodiscard]] std::size_t count(std::string_view haystack, std::string_view needle);
/// The number in attribute `name` of the first element at or after `from` (NaN if none).
[[nodiscard]] double attribute_after(std::string_view doc, std::size_t from, std::string_view name);
/// Writes the figure to $TOFPILOT_PLOT_DIR/<name>.svg when that is set.
void maybe_save(const std::string& name, const std::string& svg);

}  // namespace tofpilot::testing
