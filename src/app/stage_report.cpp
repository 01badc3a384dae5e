#include "app/stage_report.hpp"

#include <algorithm>

#include <fmt/core.h>

namespace wheatdem::app {
namespace {

bool threaded(const StageTimes& t, int stage) {
  return t.threads > 1 && t.busy[0].seconds[static_cast<std::size_t>(stage)] > 0.0;
}

double stage_sum(const StageTimes& t) {
  double sum = 0.0;
  for (double w : t.wall) sum += w;
  return sum;
}

}  // namespace

std::string stage_table(const StageTimes& t, double total_s) {
  const double total = total_s > 0.0 ? total_s : 1.0;
  std::string out = fmt::format("time per stage over {:.3f} s{}:\n", total_s,
                                t.threads > 1 ? " (each thread's busy seconds in brackets; the rest is waiting)" : "");
  const int shown = std::min(t.threads, kTimedThreads);
  for (int st = 0; st < kStageCount; ++st) {
    const double w = t.wall[static_cast<std::size_t>(st)];
    if (w <= 0.0) continue;
    out += fmt::format("  {:<11s}{:8.3f} s {:5.1f} %", kStageNames[st], w, 100.0 * w / total);
    if (threaded(t, st)) {
      out += "  [";
      for (int th = 0; th < shown; ++th)
        out += fmt::format("{}{:.3f}", th ? " " : "", t.busy[static_cast<std::size_t>(th)].seconds[static_cast<std::size_t>(st)]);
      out += "]";
    }
    out += "\n";
  }
  const double other = std::max(0.0, total_s - stage_sum(t));
  out += fmt::format("  {:<11s}{:8.3f} s {:5.1f} %\n", "other", other, 100.0 * other / total);
  return out;
}

io::Json stage_json(const StageTimes& t, double total_s) {
  io::Json j = io::Json::object();
  const int shown = std::min(t.threads, kTimedThreads);
  for (int st = 0; st < kStageCount; ++st) {
    const double w = t.wall[static_cast<std::size_t>(st)];
    if (w <= 0.0) continue;
    io::Json e = io::Json::object();
    e["seconds"] = w;
    if (threaded(t, st))
      for (int th = 0; th < shown; ++th)
        e["threads_busy_s"].push_back(t.busy[static_cast<std::size_t>(th)].seconds[static_cast<std::size_t>(st)]);
    j[kStageNames[st]] = std::move(e);
  }
  io::Json other = io::Json::object();
  other["seconds"] = std::max(0.0, total_s - stage_sum(t));
  j["other"] = std::move(other);
  return j;
}

}  // namespace wheatdem::app
