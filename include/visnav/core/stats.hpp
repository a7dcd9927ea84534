#pragma once
// Small statistics every module uses: medians and percentiles of samples.
#include <span>
#include <vector>

namespace visnav {

/// Median of `v` (the upper one, v[n/2] in sorted order, for an even count), reordering `v` in
/// place without allocating: for per-frame hot paths. `empty_value` for an empty sample.
double median_in_place(std::span<double> v, double empty_value = 0.0);

/// Median of a copy of `v` (see median_in_place).
double median(std::vector<double> v, double empty_value = 0.0);

/// The p-th percentile (0..100) with linear interpolation between order statistics; 0 for an
/// empty sample.
double percentile(std::vector<double> v, double p);

/// Quantile of the chi-square distribution with `dof` degrees of freedom at probability p in
/// (0, 1), by the Wilson-Hilferty cube-root normal approximation (relative error < 1 % for
/// dof >= 3 at the 2.5 / 97.5 % points): for NEES consistency bounds.
double chi_square_quantile(double p, double dof);

}  // namespace visnav
