#pragma once
// Small helpers for benchmark figures.
#include <algorithm>
#include <cmath>
#include <vector>

namespace unidiff {

/// The q-quantile (0..1, nearest rank) of `v`; 0 for an empty vector.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
}

}  // namespace unidiff
