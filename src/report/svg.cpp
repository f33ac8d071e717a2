#include "report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rekep::report {
namespace {

constexpr double kWidth = 760, kHeight = 260, kLeft = 64, kRight = 190, kTop = 28, kBottom = 40;
constexpr double kPlotWidth = kWidth - kLeft - kRight, kPlotHeight = kHeight - kTop - kBottom;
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

std::string svg_open(const std::string& title) {
  return "<svg class=\"chart\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kWidth) + "\" height=\"" +
         num(kHeight) + "\" viewBox=\"0 0 " + num(kWidth) + " " + num(kHeight) + "\" role=\"img\"><title>" +
         escape(title) + "</title><text x=\"" + num(kLeft) + "\" y=\"16\" font-weight=\"bold\">" + escape(title) +
         "</text>";
}

// The plot's frame, five ticks on each axis mapped by px / py, and the axis labels.
template <class X, class Y>
std::string axes(const Range& xr, const Range& yr, X px, Y py, const std::string& x_label, const std::string& y_label) {
  std::string svg = "<rect x=\"" + num(kLeft) + "\" y=\"" + num(kTop) + "\" width=\"" + num(kPlotWidth) +
                    "\" height=\"" + num(kPlotHeight) + "\" fill=\"none\" stroke=\"#888\"/>";
  for (int i = 0; i <= 4; ++i) {
    const double x = xr.lo + (xr.hi - xr.lo) * i / 4, y = yr.lo + (yr.hi - yr.lo) * i / 4;
    svg += "<text x=\"" + num(px(x)) + "\" y=\"" + num(kTop + kPlotHeight + 14) +
           "\" font-size=\"11\" text-anchor=\"middle\">" + num(x) + "</text>";
    svg += "<text x=\"" + num(kLeft - 4) + "\" y=\"" + num(py(y) + 4) + "\" font-size=\"11\" text-anchor=\"end\">" +
           num(y) + "</text>";
  }
  svg += "<text x=\"" + num(kLeft + kPlotWidth / 2) + "\" y=\"" + num(kHeight - 6) +
         "\" font-size=\"12\" text-anchor=\"middle\">" + escape(x_label) + "</text>";
  svg += "<text x=\"12\" y=\"" + num(kTop + kPlotHeight / 2) +
         "\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 12 " + num(kTop + kPlotHeight / 2) +
         ")\">" + escape(y_label) + "</text>";
  return svg;
}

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
  std::string svg = svg_open(chart.title);
  if (yr.empty()) return svg + "<text x=\"" + num(kLeft) + "\" y=\"60\">no data in the log</text></svg>";
  xr.pad();
  yr.pad();
  auto px = [&](double x) { return kLeft + (x - xr.lo) / (xr.hi - xr.lo) * kPlotWidth; };
  auto py = [&](double y) { return kTop + (yr.hi - y) / (yr.hi - yr.lo) * kPlotHeight; };
  svg += axes(xr, yr, px, py, chart.x_label, chart.y_label);
  for (const Marker& m : chart.markers) {
    const bool right = px(m.x) > kLeft + 0.8 * kPlotWidth;  // its label to the left, clear of the legend
    svg += "<line class=\"marker\" x1=\"" + num(px(m.x)) + "\" x2=\"" + num(px(m.x)) + "\" y1=\"" + num(kTop) +
           "\" y2=\"" + num(kTop + kPlotHeight) + "\" stroke=\"#999\" stroke-dasharray=\"3 3\"><title>" +
           escape(m.label) + " at " + num(m.x) + "</title></line><text x=\"" + num(px(m.x) + (right ? -2 : 2)) +
           "\" y=\"" + num(kTop + 10) + "\" font-size=\"10\" fill=\"#666\"" + (right ? " text-anchor=\"end\"" : "") +
           ">" + escape(m.label) + "</text>";
  }
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const std::string colour = kColours[i % std::size(kColours)];
    std::string d, dots;
    double last_y = 0;
    bool gap = true;  // the next point starts a new piece of line
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(y)) {
        gap = true;
        continue;
      }
      if (gap)
        d += (d.empty() ? "M" : " M") + num(px(x)) + ' ' + num(py(y));
      else if (s.steps)
        d += " L" + num(px(x)) + " " + num(py(last_y)) + " L" + num(px(x)) + " " + num(py(y));
      else
        d += " L" + num(px(x)) + " " + num(py(y));
      last_y = y;
      gap = false;
      dots += "<circle cx=\"" + num(px(x)) + "\" cy=\"" + num(py(y)) + "\" r=\"2.5\" fill=\"" + colour + "\"><title>" +
              escape(s.name) + ": " + num(y) + " at " + num(x) + "</title></circle>";
    }
    svg += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>" + dots;
    const double ly = kTop + 12 + 16 * static_cast<double>(i);
    svg += "<rect x=\"" + num(kLeft + kPlotWidth + 10) + "\" y=\"" + num(ly - 9) +
           "\" width=\"10\" height=\"10\" fill=\"" + colour + "\"/><text x=\"" + num(kLeft + kPlotWidth + 24) +
           "\" y=\"" + num(ly) + "\" font-size=\"11\">" + escape(s.name) + "</text>";
  }
  return svg + "</svg>";
}

std::string svg_histogram(const Histogram& h) {
  Range xr;
  for (double v : h.values) xr.add(v);
  std::string svg = svg_open(h.title);
  if (xr.empty()) return svg + "<text x=\"" + num(kLeft) + "\" y=\"60\">no values</text></svg>";
  xr.pad();
  const int bins = std::max(1, h.bins);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  const double width = (xr.hi - xr.lo) / bins;
  for (double v : h.values)
    if (std::isfinite(v)) ++count[static_cast<std::size_t>(std::clamp(int((v - xr.lo) / width), 0, bins - 1))];
  Range yr;
  yr.add(0);
  yr.add(*std::max_element(count.begin(), count.end()));
  auto px = [&](double x) { return kLeft + (x - xr.lo) / (xr.hi - xr.lo) * kPlotWidth; };
  auto py = [&](double y) { return kTop + (yr.hi - y) / (yr.hi - yr.lo) * kPlotHeight; };
  svg += axes(xr, yr, px, py, h.x_label, "count");
  for (int b = 0; b < bins; ++b) {
    const double lo = xr.lo + b * width, hi = lo + width, n = count[static_cast<std::size_t>(b)];
    svg += "<rect class=\"bar\" x=\"" + num(px(lo)) + "\" y=\"" + num(py(n)) + "\" width=\"" +
           num(std::max(0.5, px(hi) - px(lo) - 1)) + "\" height=\"" + num(py(0) - py(n)) + "\" fill=\"" + kColours[0] +
           "\"><title>" + num(lo) + " to " + num(hi) + ": " + num(n) + "</title></rect>";
  }
  return svg + "</svg>";
}

}  // namespace rekep::report
