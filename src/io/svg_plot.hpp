// Plots as SVG files, written by hand (no plotting library on the machine): x-y line charts
// with markers (a force-displacement curve with its peak marked, a cutting force over time)
// and grouped bar charts (threshing rate per collection box). Enough for the paper's figures,
// readable in any browser; the CSV beside each plot holds the numbers.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wheatdem::io {

struct PlotSeries {
  std::string label;       // legend text; empty: not in the legend
  std::vector<double> x;   // data units of the x axis
  std::vector<double> y;   // data units of the y axis, same length as x
  bool line = true;        // joined by a polyline
  bool markers = false;    // a dot at each point
};

// A labelled point (a peak, a measured value) drawn as a ring with its text.
struct PlotMark {
  double x = 0.0, y = 0.0;
  std::string text;
};

struct LinePlot {
  std::string title;
  std::string x_label;  // with unit, "displacement (mm)"
  std::string y_label;  // with unit, "force (N)"
  std::vector<PlotSeries> series;
  std::vector<PlotMark> marks;
};

struct BarPlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<std::string> categories;     // along x ("box 1", ...)
  std::vector<std::string> group_labels;   // one per bar in a category (legend)
  std::vector<std::vector<double>> values; // [group][category]
};

// "Nice" axis ticks covering [lo, hi]: steps of 1, 2 or 5 times a power of ten, about
// `target` of them; the first tick <= lo and the last >= hi. lo == hi widens the range.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

// The SVG text of a plot (non-finite points are skipped).
std::string svg_line_plot(const LinePlot& plot);
std::string svg_bar_plot(const BarPlot& plot);

// Writes the SVG text to `file` (through a .tmp renamed into place). Throws
// std::runtime_error naming the path on an I/O error.
void write_svg(const std::filesystem::path& file, const std::string& svg);

}  // namespace wheatdem::io
