// Order statistics of timing samples (benchmarks, run summaries).
#pragma once

#include <algorithm>
#include <vector>

namespace rekep::math {

// Percentile p ∈ [0, 100] by nearest rank (index round(p/100 · (n − 1)) of the sorted sample); 0 for none.
inline double percentile(std::vector<double> xs, double p) {
  if (xs.empty()) return 0.0;
  std::sort(xs.begin(), xs.end());
  const auto k = static_cast<std::size_t>(std::clamp(p / 100.0 * (xs.size() - 1) + 0.5, 0.0, xs.size() - 1.0));
  return xs[k];
}

inline double median(std::vector<double> xs) { return percentile(std::move(xs), 50.0); }

}  // namespace rekep::math
