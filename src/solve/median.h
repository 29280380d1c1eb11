#pragma once
// The solver's one median: of a sample, the upper middle value of an even
// one; NaN when empty.
#include <algorithm>
#include <cmath>
#include <vector>

namespace coplanar::solve {

inline double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace coplanar::solve
