#include "io/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/json.hpp"  // write_text_file_atomic

namespace wheatdem::io {
namespace {

// Page geometry, px. The plot area leaves room for tick labels on the left and below, the
// title above and the legend on the right.
constexpr double kWidth = 720, kHeight = 440;
constexpr double kLeft = 78, kRight = 170, kTop = 40, kBottom = 58;
constexpr double kAreaW = kWidth - kLeft - kRight, kAreaH = kHeight - kTop - kBottom;

// Colour-blind-safe palette (Okabe & Ito 2008).
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
const char* colour(std::size_t k) { return kColours[k % (sizeof(kColours) / sizeof(kColours[0]))]; }

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Tick label: short, no trailing zeros, exponent only for very large or small magnitudes.
std::string tick_text(double v, double step) {
  if (std::abs(v) < 1e-12 * step) v = 0.0;
  return fmt::format("{:.4g}", v);
}

struct Axis {
  double lo = 0.0, hi = 1.0;
  std::vector<double> ticks;
};

Axis make_axis(double lo, double hi) {
  Axis a;
  a.ticks = nice_ticks(lo, hi);
  a.lo = a.ticks.front();
  a.hi = a.ticks.back();
  return a;
}

std::string header(const std::string& title) {
  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"13\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      kWidth, kHeight);
  s += fmt::format("<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
                   kLeft + kAreaW / 2, escape(title));
  return s;
}

// Frame, grid, ticks and axis labels. `x_ticks` false: the caller labels x itself (bars).
std::string frame(const Axis& xa, const Axis& ya, const std::string& x_label, const std::string& y_label,
                  bool x_ticks) {
  std::string s;
  auto px = [&](double x) { return kLeft + (x - xa.lo) / (xa.hi - xa.lo) * kAreaW; };
  auto py = [&](double y) { return kTop + kAreaH - (y - ya.lo) / (ya.hi - ya.lo) * kAreaH; };
  const double ystep = ya.ticks.size() > 1 ? ya.ticks[1] - ya.ticks[0] : 1.0;
  for (double t : ya.ticks) {
    s += fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#ddd\"/>\n", kLeft, py(t),
                     kLeft + kAreaW, py(t));
    s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"end\">{}</text>\n", kLeft - 6, py(t) + 4,
                     tick_text(t, ystep));
  }
  if (x_ticks) {
    const double xstep = xa.ticks.size() > 1 ? xa.ticks[1] - xa.ticks[0] : 1.0;
    for (double t : xa.ticks) {
      s += fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#ddd\"/>\n", px(t), kTop,
                       px(t), kTop + kAreaH);
      s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{}</text>\n", px(t),
                       kTop + kAreaH + 18, tick_text(t, xstep));
    }
  }
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", kLeft, kTop,
                   kAreaW, kAreaH);
  s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", kLeft + kAreaW / 2, kHeight - 14,
                   escape(x_label));
  s += fmt::format("<text x=\"18\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0})\">{1}</text>\n",
                   kTop + kAreaH / 2, escape(y_label));
  return s;
}

std::string legend_entry(std::size_t k, const std::string& label, std::size_t row) {
  const double y = kTop + 14 + 20.0 * static_cast<double>(row);
  const double x = kLeft + kAreaW + 14;
  return fmt::format(
      "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"14\" height=\"10\" fill=\"{}\"/>\n"
      "<text x=\"{:.2f}\" y=\"{:.2f}\">{}</text>\n",
      x, y - 9, colour(k), x + 20, y, escape(label));
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0.0, hi = 1.0;
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-300 || hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
    const double pad = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= pad;
    hi += pad;
  }
  target = std::max(target, 2);
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // Of the 1-2-5 steps near the raw one, the one whose interval count is nearest the target.
  double step = mag;
  double best = std::numeric_limits<double>::infinity();
  for (double f : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    const double intervals = std::ceil(hi / (f * mag) - 1e-9) - std::floor(lo / (f * mag) + 1e-9);
    if (std::abs(intervals - target) < best) {
      best = std::abs(intervals - target);
      step = f * mag;
    }
  }
  const double first = std::floor(lo / step) * step;
  std::vector<double> ticks;
  for (double t = first;; t += step) {
    ticks.push_back(std::abs(t) < 1e-9 * step ? 0.0 : t);
    if (t >= hi - 1e-9 * step) break;
  }
  return ticks;
}

std::string svg_line_plot(const LinePlot& plot) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  auto take = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, y), yhi = std::max(yhi, y);
  };
  for (const PlotSeries& s : plot.series)
    for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) take(s.x[k], s.y[k]);
  for (const PlotMark& m : plot.marks) take(m.x, m.y);
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  const Axis xa = make_axis(xlo, xhi), ya = make_axis(ylo, yhi);
  auto px = [&](double x) { return kLeft + (x - xa.lo) / (xa.hi - xa.lo) * kAreaW; };
  auto py = [&](double y) { return kTop + kAreaH - (y - ya.lo) / (ya.hi - ya.lo) * kAreaH; };

  std::string svg = header(plot.title) + frame(xa, ya, plot.x_label, plot.y_label, true);
  std::size_t legend_row = 0;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (s.line) {
      std::string points;
      for (std::size_t p = 0; p < n; ++p)
        if (std::isfinite(s.x[p]) && std::isfinite(s.y[p]))
          points += fmt::format("{:.2f},{:.2f} ", px(s.x[p]), py(s.y[p]));
      svg += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\" points=\"{}\"/>\n", colour(k),
                         points);
    }
    if (s.markers)
      for (std::size_t p = 0; p < n; ++p)
        if (std::isfinite(s.x[p]) && std::isfinite(s.y[p]))
          svg += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"3\" fill=\"{}\"/>\n", px(s.x[p]), py(s.y[p]),
                             colour(k));
    if (!s.label.empty()) svg += legend_entry(k, s.label, legend_row++);
  }
  for (const PlotMark& m : plot.marks) {
    if (!std::isfinite(m.x) || !std::isfinite(m.y)) continue;
    svg += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"6\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\n",
                       px(m.x), py(m.y));
    svg += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\">{}</text>\n", px(m.x) + 9, py(m.y) - 8, escape(m.text));
  }
  svg += "</svg>\n";
  return svg;
}

std::string svg_bar_plot(const BarPlot& plot) {
  double ylo = 0.0, yhi = 0.0;  // bars grow from zero
  for (const auto& g : plot.values)
    for (double v : g)
      if (std::isfinite(v)) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
  const Axis ya = make_axis(ylo, yhi);
  Axis xa;
  xa.lo = 0.0;
  xa.hi = static_cast<double>(std::max<std::size_t>(plot.categories.size(), 1));
  auto py = [&](double y) { return kTop + kAreaH - (y - ya.lo) / (ya.hi - ya.lo) * kAreaH; };

  std::string svg = header(plot.title) + frame(xa, ya, plot.x_label, plot.y_label, false);
  const double slot = kAreaW / xa.hi;
  const std::size_t ngroup = std::max<std::size_t>(plot.values.size(), 1);
  const double bar = 0.8 * slot / static_cast<double>(ngroup);
  for (std::size_t c = 0; c < plot.categories.size(); ++c) {
    const double x0 = kLeft + slot * static_cast<double>(c) + 0.1 * slot;
    svg += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{}</text>\n", x0 + 0.4 * slot,
                       kTop + kAreaH + 18, escape(plot.categories[c]));
    for (std::size_t g = 0; g < plot.values.size(); ++g) {
      if (c >= plot.values[g].size() || !std::isfinite(plot.values[g][c])) continue;
      const double v = plot.values[g][c];
      const double top = py(std::max(v, 0.0)), base = py(std::min(v, 0.0));
      svg += fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"{}\"/>\n",
                         x0 + bar * static_cast<double>(g), top, bar, base - top, colour(g));
    }
  }
  for (std::size_t g = 0; g < plot.group_labels.size(); ++g) svg += legend_entry(g, plot.group_labels[g], g);
  svg += "</svg>\n";
  return svg;
}

void write_svg(const std::filesystem::path& file, const std::string& svg) { write_text_file_atomic(file, svg); }

}  // namespace wheatdem::io
