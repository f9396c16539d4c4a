#include "services/scoring/error_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/trajectory/fresh_memory.h"

namespace gtbench {

ErrorStats ComputeErrorStats(std::span<const double> errors) {
  ErrorStats stats;
  if (errors.empty()) return stats;
  const double n = static_cast<double>(errors.size());

  double sum = 0.0;
  double sse = 0.0;
  stats.min = errors[0];
  stats.max = errors[0];
  for (const double e : errors) {
    sum += e;
    sse += e * e;
    stats.min = std::min(stats.min, e);
    stats.max = std::max(stats.max, e);
  }
  stats.mean = sum / n;
  stats.sse = sse;
  stats.rmse = std::sqrt(sse / n);

  // numpy's std: the population form, from deviations (not sse/n - mean^2,
  // which cancels badly when the spread is small against the mean).
  double deviations = 0.0;
  for (const double e : errors) deviations += (e - stats.mean) * (e - stats.mean);
  stats.std = std::sqrt(deviations / n);

  std::vector<double> sorted;
  sorted.reserve(errors.size());
  internal::AdviseFreshBuffer(sorted);  // a fresh copy: see fresh_memory.h
  sorted.assign(errors.begin(), errors.end());
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
  stats.median = sorted[mid];
  if (sorted.size() % 2 == 0) {
    // The lower middle is the largest of the half that nth_element left below.
    const double lower = *std::max_element(sorted.begin(), sorted.begin() + mid);
    stats.median = 0.5 * (lower + stats.median);
  }
  return stats;
}

}  // namespace gtbench
