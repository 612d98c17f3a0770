// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/svg/svg.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "tofpilot/host/format.hpp"

namespace tofpilot::svg {

void append_escaped(std::string& out, std::string_view text) {
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
}

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  append_escaped(out, text);
  return out;
}

void append_number(std::string& out, double v) {
  // NaN, infinities and absurd magnitudes (a corrupt recording) would overflow the rounding:
  // they are drawn at 0 rather than producing invalid markup.
  if (!std::isfinite(v) || std::fabs(v) > 1e15) v = 0.0;
  long long tenths = std::llround(v * 10.0);
  if (tenths < 0) {
    out += '-';
    tenths = -tenths;
  }
  std::array<char, 24> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), tenths / 10);
  out.append(buf.data(), result.ptr);
  if (const long long frac = tenths % 10; frac != 0) {
    out += '.';
    out += static_cast<char>('0' + frac);
  }
}

std::string fixed(double v, int decimals) {
  if (std::fabs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;
  return host::fixed(v, decimals);
}

std::string trimmed(double v, int decimals) {
  std::string s = fixed(v, decimals);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s;
}

double text_width(std::string_view text, double font_px) {
  return 0.56 * font_px * static_cast<double>(text.size());
}

double nice_step(double raw_step) {
  if (!(raw_step > 0.0)) return 1.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw_step)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw_step * (1.0 - 1e-9)) return m * magnitude;
  }
  return 10.0 * magnitude;
}

int decimals_for(double step) {
  int d = 0;
  while (d < 6 && std::fabs(step * std::pow(10.0, d) - std::round(step * std::pow(10.0, d))) >
                      1e-6 * step * std::pow(10.0, d)) {
    ++d;
  }
  return d;
}

namespace {

/// matplotlib's viridis sampled at ninths; linear interpolation between them is within a few
/// levels of the real map, and it stays perceptually ordered in greyscale print.
constexpr std::array<std::array<double, 3>, 9> kViridis{{
    {0.267004, 0.004874, 0.329415},
    {0.278826, 0.175490, 0.483397},
    {0.229739, 0.322361, 0.545706},
    {0.172719, 0.448791, 0.557885},
    {0.127568, 0.566949, 0.550556},
    {0.157851, 0.683765, 0.501686},
    {0.369214, 0.788888, 0.382914},
    {0.678489, 0.863742, 0.189503},
    {0.993248, 0.906157, 0.143936},
}};

}  // namespace

std::string viridis_hex(double u) {
  u = std::clamp(u, 0.0, 1.0) * static_cast<double>(kViridis.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(u), kViridis.size() - 2);
  const double f = u - static_cast<double>(i);
  std::array<char, 8> buf{};
  std::array<int, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c) {
    const double v = kViridis[i][c] + f * (kViridis[i + 1][c] - kViridis[i][c]);
    rgb[c] = static_cast<int>(std::lround(255.0 * v));
  }
  std::snprintf(buf.data(), buf.size(), "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf.data();
}

Writer& Writer::attr(std::string_view name, double v) {
  s_ += ' ';
  s_ += name;
  s_ += "=\"";
  append_number(s_, v);
  s_ += '"';
  return *this;
}

Writer& Writer::attr(std::string_view name, std::string_view v) {
  s_ += ' ';
  s_ += name;
  s_ += "=\"";
  append_escaped(s_, v);
  s_ += '"';
  return *this;
}

Writer& Writer::text(double x, double y, std::string_view content, std::string_view cls) {
  raw("<text").attr("class", cls).attr("x", x).attr("y", y).raw(">").esc(content);
  return raw("</text>\n");
}

Writer& Writer::rotated_text(double x, double y, double deg, std::string_view content,
                             std::string_view cls) {
  raw("<text").attr("class", cls).attr("x", x).attr("y", y).raw(" transform=\"rotate(");
  num(deg).raw(" ").num(x).raw(" ").num(y).raw(")\">").esc(content);
  return raw("</text>\n");
}

Writer& Writer::line(double x1, double y1, double x2, double y2, std::string_view cls) {
  raw("<line").attr("class", cls).attr("x1", x1).attr("y1", y1).attr("x2", x2).attr("y2", y2);
  return raw("/>\n");
}

Writer& Writer::rect_open(double x, double y, double w, double h, std::string_view cls) {
  raw("<rect");
  if (!cls.empty()) attr("class", cls);
  return attr("x", x).attr("y", y).attr("width", w).attr("height", h);
}

Writer& Writer::circle_open(double cx, double cy, double r, std::string_view cls) {
  return raw("<circle").attr("class", cls).attr("cx", cx).attr("cy", cy).attr("r", r);
}

Writer& Writer::title_child(std::string_view tooltip, std::string_view closing_tag) {
  raw("><title>").esc(tooltip).raw("</title></").raw(closing_tag);
  return raw(">\n");
}

namespace {

void open_svg_element(Writer& svg, double width, double height, std::string_view title,
                      std::string_view style) {
  svg.raw(" xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"")
      .attr("width", width)
      .attr("height", height)
      .raw(" viewBox=\"0 0 ")
      .num(width)
      .raw(" ")
      .num(height)
      .raw("\">\n<title>")
      .esc(title)
      .raw("</title>\n<style type=\"text/css\">")
      .raw(style)
      .raw("</style>\n");
  // An explicit background: viewers with a dark theme would otherwise show black text on black.
  svg.rect(0, 0, width, height, "bg");
}

}  // namespace

void open_document(Writer& svg, double width, double height, std::string_view title,
                   std::string_view style) {
  svg.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg");
  open_svg_element(svg, width, height, title, style);
}

void open_nested(Writer& svg, double x, double y, double width, double height,
                 std::string_view title, std::string_view style) {
  svg.raw("<svg").attr("x", x).attr("y", y);
  open_svg_element(svg, width, height, title, style);
}

}  // namespace tofpilot::svg
