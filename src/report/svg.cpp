#include "report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rekep::report {
namespace {

constexpr double kWidth = 720, kHeight = 260, kLeft = 64, kRight = 150, kTop = 28, kBottom = 40;
constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
  void pad() {  // a flat range gets a height so it draws
    if (hi - lo < 1e-12) {
      lo -= 0.5;
      hi += 0.5;
    }
  }
};

}  // namespace

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  return out;
}

std::string svg_chart(const Chart& chart) {
  Range xr, yr;
  for (const Series& s : chart.series)
    for (const auto& [x, y] : s.points)
      if (std::isfinite(y)) {
        xr.add(x);
        yr.add(y);
      }
  for (const Marker& m : chart.markers) xr.add(m.x);
  std::string svg = "<svg class=\"chart\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kWidth) +
                    "\" height=\"" + num(kHeight) + "\" viewBox=\"0 0 " + num(kWidth) + " " + num(kHeight) +
                    "\" role=\"img\"><title>" + escape(chart.title) + "</title>";
  svg += "<text x=\"" + num(kLeft) + "\" y=\"16\" font-weight=\"bold\">" + escape(chart.title) + "</text>";
  if (yr.empty()) return svg + "<text x=\"" + num(kLeft) + "\" y=\"60\">no data in the log</text></svg>";
  xr.pad();
  yr.pad();
  const double pw = kWidth - kLeft - kRight, ph = kHeight - kTop - kBottom;
  auto px = [&](double x) { return kLeft + (x - xr.lo) / (xr.hi - xr.lo) * pw; };
  auto py = [&](double y) { return kTop + (yr.hi - y) / (yr.hi - yr.lo) * ph; };
  svg += "<rect x=\"" + num(kLeft) + "\" y=\"" + num(kTop) + "\" width=\"" + num(pw) + "\" height=\"" + num(ph) +
         "\" fill=\"none\" stroke=\"#888\"/>";
  for (int i = 0; i <= 4; ++i) {  // five ticks an axis
    const double x = xr.lo + (xr.hi - xr.lo) * i / 4, y = yr.lo + (yr.hi - yr.lo) * i / 4;
    svg += "<text x=\"" + num(px(x)) + "\" y=\"" + num(kTop + ph + 14) + "\" font-size=\"11\" text-anchor=\"middle\">" +
           num(x) + "</text>";
    svg += "<text x=\"" + num(kLeft - 4) + "\" y=\"" + num(py(y) + 4) + "\" font-size=\"11\" text-anchor=\"end\">" +
           num(y) + "</text>";
  }
  svg += "<text x=\"" + num(kLeft + pw / 2) + "\" y=\"" + num(kHeight - 6) + "\" font-size=\"12\" text-anchor=\"middle\">" +
         escape(chart.x_label) + "</text>";
  svg += "<text x=\"12\" y=\"" + num(kTop + ph / 2) + "\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 12 " +
         num(kTop + ph / 2) + ")\">" + escape(chart.y_label) + "</text>";
  for (const Marker& m : chart.markers)
    svg += "<line class=\"marker\" x1=\"" + num(px(m.x)) + "\" x2=\"" + num(px(m.x)) + "\" y1=\"" + num(kTop) +
           "\" y2=\"" + num(kTop + ph) + "\" stroke=\"#999\" stroke-dasharray=\"3 3\"><title>" + escape(m.label) +
           " at " + num(m.x) + "</title></line><text x=\"" + num(px(m.x) + 2) + "\" y=\"" + num(kTop + 10) +
           "\" font-size=\"10\" fill=\"#666\">" + escape(m.label) + "</text>";
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const std::string colour = kColours[i % std::size(kColours)];
    std::string d, dots;
    double last_y = 0;
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(y)) continue;
      if (d.empty()) d = 'M' + num(px(x)) + ' ' + num(py(y));
      else if (s.steps) d += " L" + num(px(x)) + " " + num(py(last_y)) + " L" + num(px(x)) + " " + num(py(y));
      else d += " L" + num(px(x)) + " " + num(py(y));
      last_y = y;
      dots += "<circle cx=\"" + num(px(x)) + "\" cy=\"" + num(py(y)) + "\" r=\"2.5\" fill=\"" + colour + "\"><title>" +
              escape(s.name) + ": " + num(y) + " at " + num(x) + "</title></circle>";
    }
    svg += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>" + dots;
    const double ly = kTop + 12 + 16 * static_cast<double>(i);
    svg += "<rect x=\"" + num(kLeft + pw + 10) + "\" y=\"" + num(ly - 9) + "\" width=\"10\" height=\"10\" fill=\"" +
           colour + "\"/><text x=\"" + num(kLeft + pw + 24) + "\" y=\"" + num(ly) + "\" font-size=\"11\">" +
           escape(s.name) + "</text>";
  }
  return svg + "</svg>";
}

}  // namespace rekep::report
