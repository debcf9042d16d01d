// Small maths defined once: angle constants and order statistics.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace grasp {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;  // radians per degree: 30 * kDeg

// The upper median of `v`: element n / 2 of the sorted values (for an even count the larger middle one, always a
// value that occurs in `v`). An empty `v` has no median: NaN.
inline double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The p-quantile (0 <= p <= 1) with linear interpolation between order statistics; NaN for an empty `v`.
inline double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace grasp
