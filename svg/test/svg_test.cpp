// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/svg/svg.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "testing/svg_check.hpp"

namespace tofpilot::svg {
namespace {

using testing::xml_problem;

TEST(XmlChecker, AcceptsAndRejects) {
  EXPECT_EQ(xml_problem("<?xml version=\"1.0\"?>\n<a x='1' y=\"&amp;\"><b/>t&lt;<!-- c --></a>"),
            "");
  EXPECT_NE(xml_problem("<a><b></a></b>"), "");
  EXPECT_NE(xml_problem("<a>x & y</a>"), "");
  EXPECT_NE(xml_problem("<a t=\"<\"/>"), "");
  EXPECT_NE(xml_problem("<a x=\"1\" x=\"2\"/>"), "");
  EXPECT_NE(xml_problem("<a/><b/>"), "");
  EXPECT_NE(xml_problem("<a>"), "");
  EXPECT_NE(xml_problem("<a x=1/>"), "");
}

TEST(SvgEscape, EscapesTheFiveSpecialCharactersAndBlanksControlCharacters) {
  EXPECT_EQ(escape("a<b>&\"c'd"), "a&lt;b&gt;&amp;&quot;c&apos;d");
  EXPECT_EQ(escape(std::string("x\x01y\tz\n", 6)), "x y\tz\n");
  EXPECT_EQ(escape(""), "");
}

TEST(SvgNumbers, TenthsWithoutTrailingZeroAndNeverNegativeZero) {
  std::string s;
  append_number(s, 12.0);
  s += ' ';
  append_number(s, -3.25);
  s += ' ';
  append_number(s, 0.04);
  EXPECT_EQ(s, "12 -3.3 0");  // llround: -3.25 -> -33 tenths
  std::string odd;
  for (const double v : {std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity(), -1e300}) {
    append_number(odd, v);
    odd += ' ';
  }
  EXPECT_EQ(odd, "0 0 0 ");  // never an overflow (UBSan) or "nan" in the markup
  EXPECT_EQ(fixed(-0.0004, 2), "0.00");
  EXPECT_EQ(fixed(1.005, 1), "1.0");
  EXPECT_EQ(trimmed(1.50, 2), "1.5");
  EXPECT_EQ(trimmed(2.0, 2), "2");
}

TEST(SvgAxes, NiceStepsAreOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(nice_step(0.3), 0.5);
  EXPECT_DOUBLE_EQ(nice_step(0.2), 0.2);  // an exact nice number stays
  EXPECT_DOUBLE_EQ(nice_step(7), 10);
  EXPECT_DOUBLE_EQ(nice_step(120), 200);
  EXPECT_DOUBLE_EQ(nice_step(0), 1);
  EXPECT_DOUBLE_EQ(nice_step(std::numeric_limits<double>::quiet_NaN()), 1);
  EXPECT_EQ(decimals_for(0.5), 1);
  EXPECT_EQ(decimals_for(0.25), 2);
  EXPECT_EQ(decimals_for(20), 0);
}

TEST(SvgColours, ViridisEndsAndClamps) {
  EXPECT_EQ(viridis_hex(0.0), "#440154");
  EXPECT_EQ(viridis_hex(1.0), "#fde725");
  EXPECT_EQ(viridis_hex(-5.0), viridis_hex(0.0));
  EXPECT_EQ(viridis_hex(9.0), viridis_hex(1.0));
}

TEST(SvgWriter, ADocumentWithANestedOneIsWellFormed) {
  Writer w(256);
  open_document(w, 200, 100, "page <1>", ".bg{fill:#fff}");
  w.text(10, 20, "a & b", "t").line(0, 0, 10, 10, "l");
  w.rect_open(1, 2, 3, 4, "r").title_child("it's", "rect");
  open_nested(w, 0, 50, 100, 40, "inner", "");
  w.circle_open(5, 5, 2, "c").raw("/>\n").raw("</svg>\n");
  w.rotated_text(1, 1, -90, "y", "t").raw("</svg>\n");
  EXPECT_EQ(xml_problem(w.str()), "");
  EXPECT_EQ(w.str().rfind("<?xml", 0), 0U);
  EXPECT_NE(w.str().find("<svg x=\"0\" y=\"50\" xmlns="), std::string::npos);
  EXPECT_NE(w.str().find("<title>it&apos;s</title>"), std::string::npos);
}

}  // namespace
}  // namespace tofpilot::svg
