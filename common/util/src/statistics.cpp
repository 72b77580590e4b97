#include "cdemo/util/statistics.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>

namespace cdemo::util {

MeanStd mean_and_std(const std::vector<double>& values) {
  MeanStd out;
  if (values.empty()) return out;
  double sum = 0.0;
  for (double v : values) sum += v;
  out.mean = sum / static_cast<double>(values.size());
  if (values.size() < 2) return out;
  double squares = 0.0;
  for (double v : values) squares += (v - out.mean) * (v - out.mean);
  out.std = std::sqrt(squares / static_cast<double>(values.size() - 1));
  return out;
}

double student_t_quantile(double probability, double degrees) {
  if (!(probability > 0.0 && probability < 1.0)) {
    throw std::domain_error("student_t_quantile: probability must be in (0, 1)");
  }
  if (!(degrees > 0.0) || !std::isfinite(degrees)) {
    throw std::domain_error("student_t_quantile: degrees of freedom must be positive");
  }
  return boost::math::quantile(boost::math::students_t_distribution<double>(degrees), probability);
}

MeanInterval mean_interval(const std::vector<double>& values, double confidence) {
  MeanInterval out;
  const auto stats = mean_and_std(values);
  out.n = static_cast<int>(values.size());
  out.mean = out.low = out.high = stats.mean;
  if (values.size() < 2) return out;
  const double n = static_cast<double>(values.size());
  const double half =
      student_t_quantile(0.5 + confidence / 2.0, n - 1.0) * stats.std / std::sqrt(n);
  out.low = stats.mean - half;
  out.high = stats.mean + half;
  out.defined = true;
  return out;
}

MeanInterval welch_difference(const std::vector<double>& a, const std::vector<double>& b,
                              double confidence) {
  MeanInterval out;
  const auto sa = mean_and_std(a);
  const auto sb = mean_and_std(b);
  out.n = static_cast<int>(a.size() + b.size());
  out.mean = out.low = out.high = sa.mean - sb.mean;
  if (a.size() < 2 || b.size() < 2) return out;
  out.defined = true;
  const double va = sa.std * sa.std / static_cast<double>(a.size());
  const double vb = sb.std * sb.std / static_cast<double>(b.size());
  if (va + vb <= 0.0) return out;
  const double degrees = (va + vb) * (va + vb) /
                         (va * va / static_cast<double>(a.size() - 1) +
                          vb * vb / static_cast<double>(b.size() - 1));
  const double half = student_t_quantile(0.5 + confidence / 2.0, degrees) * std::sqrt(va + vb);
  out.low = out.mean - half;
  out.high = out.mean + half;
  return out;
}

Proportion wilson_interval(int successes, int n, double confidence) {
  Proportion out;
  if (n <= 0) return out;
  const double z =
      boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 + confidence / 2.0);
  const double p = static_cast<double>(successes) / n;
  const double denom = 1 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / denom;
  out.rate = p;
  out.low = centre - half;
  out.high = centre + half;
  return out;
}

}  // namespace cdemo::util
