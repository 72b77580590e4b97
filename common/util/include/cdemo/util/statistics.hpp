#pragma once

#include <vector>

namespace cdemo::util {

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1); 0 for fewer than two values
};

// Mean and sample standard deviation; both 0 for no values.
[[nodiscard]] MeanStd mean_and_std(const std::vector<double>& values);

}  // namespace cdemo::util
