// SVG plots: axis ticks are "nice" and cover the data, and the drawn points land where the
// data say (a mark drawn at a series' point has that point's pixel coordinates).
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "io/svg_plot.hpp"

using namespace wheatdem::io;

namespace {

TEST(SvgPlot, NiceTicksCoverTheRangeInSteps125) {
  for (auto [lo, hi] : {std::pair{0.0, 14.9}, {-3.2, 0.7}, {1e-6, 7.3e-6}, {100.0, 100.0}, {0.0, 1.0}}) {
    const auto t = nice_ticks(lo, hi);
    ASSERT_GE(t.size(), 2u);
    EXPECT_LE(t.front(), lo);
    EXPECT_GE(t.back(), hi);
    const double step = t[1] - t[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9)
        << "step " << step;
    EXPECT_LE(t.size(), 13u);
  }
  const auto t = nice_ticks(0.0, 14.9);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 2.0);
  EXPECT_DOUBLE_EQ(t.back(), 16.0);
}

TEST(SvgPlot, LinePlotPlacesPointsAndMarksConsistently) {
  LinePlot p;
  p.title = "tensile test <internode 1>";
  p.x_label = "displacement (mm)";
  p.y_label = "force (N)";
  PlotSeries s;
  s.label = "simulated";
  for (int k = 0; k <= 10; ++k) {
    s.x.push_back(k);
    s.y.push_back(k <= 7 ? 2.0 * k : 0.0);
  }
  s.y[3] = std::nan("");  // skipped, not drawn as garbage
  p.series.push_back(s);
  p.marks.push_back({7.0, 14.0, "peak 14 N"});
  const std::string svg = svg_line_plot(p);
  EXPECT_NE(svg.find("&lt;internode 1&gt;"), std::string::npos) << "title must be escaped";
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("points=\"([^\"]*)\"")));
  const std::string points = m[1];
  EXPECT_EQ(std::count(points.begin(), points.end(), ','), 10) << "11 points less the NaN";
  // The 8th point drawn (x = 7) and the mark's ring share pixel coordinates.
  std::regex pair_re("([0-9.]+),([0-9.]+) ");
  auto it = std::sregex_iterator(points.begin(), points.end(), pair_re);
  std::advance(it, 6);  // points 0,1,2,4,5,6,7: the 7th drawn is x = 7
  const std::string px = (*it)[1], py = (*it)[2];
  EXPECT_NE(svg.find("<circle cx=\"" + px + "\" cy=\"" + py + "\" r=\"6\""), std::string::npos);
  EXPECT_EQ(svg.rfind("</svg>"), svg.size() - 7);
}

TEST(SvgPlot, BarPlotDrawsOneBarPerValue) {
  BarPlot b;
  b.categories = {"box 1", "box 2", "box 3"};
  b.group_labels = {"simulated", "measured"};
  b.values = {{0.1, 0.2, 0.3}, {0.15, 0.25, std::nan("")}};
  const std::string svg = svg_bar_plot(b);
  std::size_t bars = 0;
  for (std::size_t at = svg.find("<rect x="); at != std::string::npos; at = svg.find("<rect x=", at + 1)) ++bars;
  // 5 finite bars, 2 legend swatches, 1 frame.
  EXPECT_EQ(bars, 5u + 2u + 1u);
}

}  // namespace
