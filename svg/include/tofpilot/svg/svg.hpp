// SPDX-License-Identifier: Apache-2.0
// Writing SVG 1.1 text: escaping, number formatting, a small element builder, the document
// frame, axis steps and the viridis colour map. Every plot of tofpilot (the simulator's floor
// plans and sweeps, `tofpilot plot`) writes through this. Plain string building, no
// allocation per number: a 100-drone floor plan holds a million track points.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace tofpilot::svg {

/// Appends `text` with XML's five special characters escaped. Control characters other than
/// tab, newline and carriage return are not allowed in XML 1.0, so they become spaces.
void append_escaped(std::string& out, std::string_view text);
/// `text` escaped as by append_escaped.
[[nodiscard]] std::string escape(std::string_view text);
/// Appends `v` rounded to a tenth, without a trailing ".0" (a tenth of a pixel is below what
/// any viewer shows); a value that is not finite or beyond 1e15 is written as 0.
void append_number(std::string& out, double v);

/// `v` with `decimals` decimals; never "-0.0".
[[nodiscard]] std::string fixed(double v, int decimals);
/// `v` with at most `decimals` decimals, trailing zeros dropped ("0.5", "1", "1.25").
[[nodiscard]] std::string trimmed(double v, int decimals);
/// Rough width of `text` at `font_px` in a sans-serif font, for layout only.
[[nodiscard]] double text_width(std::string_view text, double font_px);

/// A "nice" axis step (1, 2 or 5 times a power of ten) of at least `raw_step`; 1 for a step
/// that is not positive.
[[nodiscard]] double nice_step(double raw_step);
/// Decimals that show every multiple of `step` exactly (for steps from nice_step).
[[nodiscard]] int decimals_for(double step);

/// "#rrggbb" of matplotlib's viridis colour map at u in [0, 1] (clamped).
[[nodiscard]] std::string viridis_hex(double u);

/// A builder over the output string: each call appends one piece of markup.
class Writer {
 public:
  explicit Writer(std::size_t reserve_bytes) { s_.reserve(reserve_bytes); }
  Writer& raw(std::string_view t) {
    s_ += t;
    return *this;
  }
  Writer& num(double v) {
    append_number(s_, v);
    return *this;
  }
  Writer& esc(std::string_view t) {
    append_escaped(s_, t);
    return *this;
  }
  Writer& attr(std::string_view name, double v);
  Writer& attr(std::string_view name, std::string_view v);
  /// "x,y " (a polyline or polygon point).
  Writer& point(double x, double y) {
    append_number(s_, x);
    s_ += ',';
    append_number(s_, y);
    s_ += ' ';
    return *this;
  }
  /// <text>; `cls` carries font and anchor (the document's style sheet).
  Writer& text(double x, double y, std::string_view content, std::string_view cls);
  /// <text> rotated by `deg` (counter-clockwise on the page when negative) about its anchor.
  Writer& rotated_text(double x, double y, double deg, std::string_view content,
                       std::string_view cls);
  Writer& line(double x1, double y1, double x2, double y2, std::string_view cls);
  /// Opens a <rect ...; the caller closes it with "/>" or adds a <title>.
  Writer& rect_open(double x, double y, double w, double h, std::string_view cls);
  Writer& rect(double x, double y, double w, double h, std::string_view cls) {
    return rect_open(x, y, w, h, cls).raw("/>\n");
  }
  Writer& circle_open(double cx, double cy, double r, std::string_view cls);
  /// Closes an open element with a tooltip: "><title>...</title></closing_tag>".
  Writer& title_child(std::string_view tooltip, std::string_view closing_tag);
  [[nodiscard]] std::string& str() noexcept { return s_; }

 private:
  std::string s_;
};

/// The XML declaration, the <svg> element of `width` x `height` px with `title` and the CSS
/// `style`, and a full-size rect of class "bg" (viewers with a dark theme would otherwise show
/// dark text on black). The caller appends the content and "</svg>\n".
void open_document(Writer& svg, double width, double height, std::string_view title,
                   std::string_view style);
/// The same as an <svg> element nested at (`x`, `y`) px in the page `svg` is writing (no XML
/// declaration); the caller closes it with "</svg>\n".
void open_nested(Writer& svg, double x, double y, double width, double height,
                 std::string_view title, std::string_view style);

}  // namespace tofpilot::svg
