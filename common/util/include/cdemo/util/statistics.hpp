#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace cdemo::util {

// The p-quantile (p in [0, 1]) by nearest rank on the sorted values: the value at index
// round(p * (n - 1)); NaN for no values. The one definition the benches and tests use
// (issue 26: five copies with three definitions).
[[nodiscard]] inline double percentile(std::vector<double> values, double p) {
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const double at = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  return values[std::min(values.size() - 1, static_cast<std::size_t>(at + 0.5))];
}

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1); 0 for fewer than two values
};

// Mean and sample standard deviation; both 0 for no values.
[[nodiscard]] MeanStd mean_and_std(const std::vector<double>& values);

// The quantile of Student's t distribution with `degrees` degrees of freedom (exact,
// Boost.Math). Throws std::domain_error for a probability outside (0, 1) or
// degrees <= 0.
[[nodiscard]] double student_t_quantile(double probability, double degrees);

// A mean with its two-sided confidence interval (Student t). With fewer than two
// values the interval is the mean itself and `defined` is false.
struct MeanInterval {
  double mean = 0.0;
  double low = 0.0;
  double high = 0.0;
  int n = 0;
  bool defined = false;
};
[[nodiscard]] MeanInterval mean_interval(const std::vector<double>& values,
                                         double confidence = 0.95);

// Welch's two-sample comparison of mean(a) - mean(b): the difference with its
// two-sided confidence interval (Welch-Satterthwaite degrees of freedom). Undefined
// (defined == false) with fewer than two values on either side; when both samples
// are constant the interval is the difference itself.
[[nodiscard]] MeanInterval welch_difference(const std::vector<double>& a,
                                            const std::vector<double>& b,
                                            double confidence = 0.95);

// Wilson score interval of a proportion successes/n at the given confidence.
struct Proportion {
  double rate = 0.0;
  double low = 0.0;
  double high = 0.0;
};
[[nodiscard]] Proportion wilson_interval(int successes, int n, double confidence = 0.95);

}  // namespace cdemo::util
