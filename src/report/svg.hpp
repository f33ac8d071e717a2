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

// <svg> of the chart with axes, ticks, a legend and one <title> per point (its value on hover). A chart with no
// point says so in the SVG instead of drawing empty axes.
std::string svg_chart(const Chart& chart);

// Text made safe inside HTML/SVG elements and attributes.
std::string escape(const std::string& text);

}  // namespace rekep::report
