#pragma once
// Small statistics every module uses: medians and percentiles of samples.
#include <span>
#include <vector>

namespace visnav::core {

/// Median of `v` (the upper one, v[n/2] in sorted order, for an even count), reordering `v` in
/// place without allocating: for per-frame hot paths. `empty_value` for an empty sample.
double median_in_place(std::span<double> v, double empty_value = 0.0);

/// Median of a copy of `v` (see median_in_place).
double median(std::vector<double> v, double empty_value = 0.0);

/// The p-th percentile (0..100) with linear interpolation between order statistics; 0 for an
/// empty sample.
double percentile(std::vector<double> v, double p);

/// Quantile of the chi-square distribution with `dof` degrees of freedom at probability p in
/// (0, 1), by the Wilson-Hilferty cube-root normal approximation: for NEES consistency bounds.
/// Within 0.1 % at the 2.5 / 97.5 % points for 48 dof, 0.1 % at the 95 % point for 3 dof, but
/// 16 % low at the 2.5 % point for 3 dof (0.181 vs 0.216): use it for dof >= ~30 in the tails.
double chi_square_quantile(double p, double dof);

}  // namespace visnav::core

// Every module uses these: visible as visnav::median_in_place too (docs/architecture.md, Names).
namespace visnav {
using core::median_in_place;
using core::median;
using core::percentile;
using core::chi_square_quantile;
}  // namespace visnav
