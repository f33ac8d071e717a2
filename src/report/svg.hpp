// Line charts as inline SVG, drawn by the project (the report works offline, with no script library).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rekep::report {

struct Series {
  std::string name;
  std::vector<std::pair<double, double>> points;  // (x, y) in data units; non-finite y are skipped
  bool steps = false;                             // a staircase (held until the next point) instead of a line
};

struct Marker {
  double x = 0;
  std::string label;  // drawn as a vertical line with this label above it
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<Marker> markers;
};

// <svg> of the chart with axes, ticks, a legend and one <title> per point (its value on hover); a non-finite y
// breaks its series' line (a gap). A chart with no point says so in the SVG instead of drawing empty axes.
std::string svg_chart(const Chart& chart);

// A histogram of `values` (non-finite ones left out) in `bins` equal bins from their least to their greatest.
struct Histogram {
  std::string title, x_label;
  std::vector<double> values;
  int bins = 20;
};
// <svg> of its bars (one <title> per bar: its range and count) with axes; with no value it says so.
std::string svg_histogram(const Histogram& h);

// Text made safe inside HTML/SVG elements and attributes.
std::string escape(const std::string& text);

}  // namespace rekep::report
