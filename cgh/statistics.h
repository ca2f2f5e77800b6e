// Small statistics shared by the benches and reports.
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

namespace holocast::cgh {

// The median: the middle value, or the mean of the two middle values of an even count; `empty`
// (NaN unless the caller names another value) when there are none.
inline double median(std::vector<double> v,
                     double empty = std::numeric_limits<double>::quiet_NaN()) {
  if (v.empty()) return empty;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace holocast::cgh
