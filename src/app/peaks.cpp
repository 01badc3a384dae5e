#include "app/peaks.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace wheatdem::app {

std::vector<SeriesPeak> find_peaks(const std::vector<double>& time, const std::vector<double>& value, int count,
                                   double min_separation) {
  const std::size_t n = std::min(time.size(), value.size());
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = std::fabs(value[k]);
    if (!(a > 0.0)) continue;
    const bool rises = k == 0 || a >= std::fabs(value[k - 1]);
    const bool falls = k + 1 == n || a > std::fabs(value[k + 1]);
    if (rises && falls) candidates.push_back(k);
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](std::size_t a, std::size_t b) { return std::fabs(value[a]) > std::fabs(value[b]); });
  std::vector<SeriesPeak> out;
  for (const std::size_t k : candidates) {
    if (static_cast<int>(out.size()) >= count) break;
    bool shadowed = false;
    for (const SeriesPeak& p : out) shadowed |= std::fabs(time[k] - p.time) < min_separation;
    if (!shadowed) out.push_back({time[k], value[k]});
  }
  return out;
}

}  // namespace wheatdem::app
