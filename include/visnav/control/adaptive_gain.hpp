#pragma once
// Adaptive servo gain in the form ViSP uses (vpAdaptiveGain): large when the error is small, so
// the end of the motion is not slow, and small when the error is large, so the first commands are
// not excessive:
//   lambda(x) = (l0 - linf) * exp(-(l0' / (l0 - linf)) * x) + linf,
// with lambda(0) = l0, lambda(inf) = linf and d lambda / dx (0) = -l0'.
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::control {

struct AdaptiveGain {
  double gain_at_zero = 0.5;      ///< l0, gain for a vanishing error (1/s)
  double gain_at_infinity = 0.5;  ///< linf, gain for a very large error (1/s)
  double slope_at_zero = 0.0;     ///< l0' > 0: how fast the gain falls from l0 (0 when constant)

  static AdaptiveGain constant(double gain) { return {gain, gain, 0.0}; }

  bool is_constant() const { return gain_at_zero == gain_at_infinity; }

  /// Throws visnav::Error unless 0 < linf <= l0 (finite) and l0' > 0 for a non-constant gain.
  void validate() const {
    require(std::isfinite(gain_at_zero) && std::isfinite(gain_at_infinity) &&
                std::isfinite(slope_at_zero),
            "adaptive gain: non-finite parameter ({}, {}, {})", gain_at_zero, gain_at_infinity,
            slope_at_zero);
    require(gain_at_infinity > 0.0, "adaptive gain: gain_at_infinity {} must be > 0",
            gain_at_infinity);
    require(gain_at_zero >= gain_at_infinity,
            "adaptive gain: gain_at_zero {} must be >= gain_at_infinity {}", gain_at_zero,
            gain_at_infinity);
    if (!is_constant()) {
      require(slope_at_zero > 0.0,
              "adaptive gain: slope_at_zero {} must be > 0 when gain_at_zero != gain_at_infinity",
              slope_at_zero);
    }
  }

  /// Gain for an error norm x >= 0 (the caller picks the norm; IbvsController uses the 2-norm of
  /// the normalised-coordinate error).
  double operator()(double error_norm) const {
    if (is_constant()) return gain_at_zero;
    const double a = gain_at_zero - gain_at_infinity;
    return a * std::exp(-(slope_at_zero / a) * error_norm) + gain_at_infinity;
  }
};

}  // namespace visnav::control
