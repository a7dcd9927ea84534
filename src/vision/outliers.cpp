#include "visnav/vision/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "visnav/core/error.hpp"

namespace visnav::vision {

std::vector<MatchOutliers::Swap> MatchOutliers::draw(std::size_t n) const {
  if (!any() || n < 2) return {};
  const auto k = std::min(n, static_cast<std::size_t>(std::lround(fraction * static_cast<double>(n))));
  // Partial Fisher-Yates: the first k of a random permutation are the matches made wrong.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (std::size_t i = 0; i < k; ++i)
    std::swap(order[i], order[i + static_cast<std::size_t>(rng->index(n - i))]);
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k));
  std::vector<Swap> swaps;
  swaps.reserve(k);
  for (std::size_t i = 0; i < k; ++i) {
    // Another match, uniformly: draw among n - 1 and skip the match itself.
    std::size_t from = static_cast<std::size_t>(rng->index(n - 1));
    if (from >= order[i]) ++from;
    swaps.push_back({order[i], from});
  }
  return swaps;
}

MatchOutliers make_match_outliers(double fraction, std::uint64_t seed) {
  require(std::isfinite(fraction) && fraction >= 0.0 && fraction <= 1.0,
          "faults.outlier_match_fraction must be in [0, 1], got {}", fraction);
  MatchOutliers m;
  m.fraction = fraction;
  if (fraction > 0.0) m.rng = std::make_shared<Rng>(seed);
  return m;
}

}  // namespace visnav::vision
