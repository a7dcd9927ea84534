#pragma once
// Injected outlier matches (a scenario's `faults.outlier_match_fraction`): a fraction of the
// correspondences handed to a robust estimator is made wrong, each taking the second point of
// another match, i.e. a real feature elsewhere in the image, as a mismatch would. One helper for
// every matching stage (epipolar homing, the visual map's retrieval and PnP, stereo odometry);
// its draws come from the run's seeded fault stream, so a faulted run is reproducible.
#include <cstddef>
#include <memory>
#include <vector>

#include "visnav/core/rng.hpp"

namespace visnav::vision {

struct MatchOutliers {
  double fraction = 0.0;     ///< of the matches made wrong (0: off)
  std::shared_ptr<Rng> rng;  ///< shared by copies of the options: one stream per run

  bool any() const { return fraction > 0.0 && rng != nullptr; }

  /// Match `index` takes the second point of match `from`.
  struct Swap {
    std::size_t index, from;
  };
  /// round(fraction * n) distinct matches of `n`, ascending, each paired with another one;
  /// nothing when off or n < 2.
  std::vector<Swap> draw(std::size_t n) const;

  /// Makes the drawn matches wrong in each parallel array of second points (e.g. the left and the
  /// right pixels of a stereo match, swapped together); returns the indices made wrong.
  template <typename... V>
  std::vector<std::size_t> apply(V&... seconds) const {
    static_assert(sizeof...(V) >= 1);
    const std::size_t n = first_size(seconds...);
    const std::vector<Swap> swaps = draw(n);
    (swap_in(seconds, swaps), ...);
    std::vector<std::size_t> out;
    out.reserve(swaps.size());
    for (const Swap& s : swaps) out.push_back(s.index);
    return out;
  }

 private:
  template <typename V, typename... R>
  static std::size_t first_size(const V& v, const R&...) {
    return v.size();
  }
  template <typename V>
  static void swap_in(V& points, const std::vector<Swap>& swaps) {
    // Read every source before writing: a source may itself be made wrong.
    std::vector<typename V::value_type> taken;
    taken.reserve(swaps.size());
    for (const Swap& s : swaps) taken.push_back(points[s.from]);
    for (std::size_t k = 0; k < swaps.size(); ++k) points[swaps[k].index] = taken[k];
  }
};

/// The injection of `fraction` drawn from a stream seeded by `seed` (a run's fault seed).
MatchOutliers make_match_outliers(double fraction, std::uint64_t seed);

}  // namespace visnav::vision
