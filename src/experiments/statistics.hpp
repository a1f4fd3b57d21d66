#pragma once
/// Summary statistics of a campaign's or a benchmark's samples.

#include <span>

namespace fras::experiments {

struct MeanStd {
  double mean = 0.0;
  double stddev = 0.0;  ///< sample standard deviation (n − 1); 0 with fewer than 2 values
};

/// Mean and sample standard deviation of `values`, in their unit; both 0 for no values.
MeanStd mean_std(std::span<const double> values);

}  // namespace fras::experiments
