#include "experiments/statistics.hpp"

#include <cmath>

namespace fras::experiments {

MeanStd mean_std(std::span<const double> values) {
  MeanStd s;
  if (values.empty()) return s;
  for (double v : values) s.mean += v;
  s.mean /= static_cast<double>(values.size());
  if (values.size() < 2) return s;
  double sum = 0.0;
  for (double v : values) sum += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(sum / static_cast<double>(values.size() - 1));
  return s;
}

}  // namespace fras::experiments
