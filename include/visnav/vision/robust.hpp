#pragma once
// Robust estimation of two-view relations: RANSAC, MSAC and Torr's MAPSAC ("Bayesian model
// estimation and selection for epipolar geometry", cited as [16] by "Nonholonomic epipolar
// visual servoing"), with an adaptive iteration count, bail-out scoring, local optimisation
// (LO-RANSAC: re-estimation from the inliers) and optional PROSAC-like ordering by match score.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace visnav::vision {

enum class RobustMethod {
  kRansac,  ///< count of inliers
  kMsac,    ///< truncated quadratic: sum min(e^2, t^2)
  kMapsac,  ///< Torr's MAP cost: -log of the inlier/outlier mixture, bounded; gamma by EM
};

struct RobustOptions {
  RobustMethod method = RobustMethod::kMapsac;
  /// Noise standard deviation of the point coordinates (pixels). The inlier threshold is
  /// sqrt(chi2_0.95(codim)) * sigma (1.96 sigma for F, 2.45 sigma for H) unless set below.
  double sigma_px = 1.0;
  double threshold_px = 0.0;  ///< > 0 overrides the inlier threshold (distance, pixels)
  double confidence = 0.999;  ///< adaptive stopping: P(at least one all-inlier sample)
  int max_iterations = 2000;
  int min_iterations = 20;
  bool local_optimisation = true;
  /// Final refinement on the inliers: Levenberg-Marquardt on Sampson distances for F
  /// (rank 2 kept by an SVD parametrisation), iterated weighted DLT for H.
  bool refine = true;
  /// Sample first from the best-scored matches, growing the pool (PROSAC-like). Needs scores.
  bool prosac = true;
  /// Size of the region outliers spread over (pixels, MAPSAC's uniform outlier density);
  /// <= 0 uses the extent of the points.
  double outlier_range_px = 0.0;
  std::uint64_t seed = 1;
};

struct RobustResult {
  bool ok = false;
  std::string status = "not run";
  Eigen::Matrix3d model = Eigen::Matrix3d::Zero();  ///< F or H, pixels, unit Frobenius norm
  std::vector<std::uint8_t> inlier_mask;            ///< 1 = inlier, one per correspondence
  int num_inliers = 0;
  int iterations = 0;
  int local_optimisations = 0;
  double threshold_px = 0.0;  ///< inlier threshold used (distance)
  double inlier_ratio = 0.0;  ///< MAPSAC: EM mixing weight gamma; otherwise inliers / n
  double cost = 0.0;          ///< final robust cost of the model
  double inlier_rms_px = 0.0;  ///< RMS geometric error of the inliers (Sampson for F)
};

/// General fundamental matrix from the 7-point minimal solver (up to 3 solutions per sample).
RobustResult estimate_fundamental(std::span<const Eigen::Vector2d> x1,
                                  std::span<const Eigen::Vector2d> x2,
                                  const RobustOptions& options = {},
                                  std::span<const float> scores = {});

/// Homography from 4-point normalised DLT samples; errors are symmetric transfer / 4, which
/// approximates the squared geometric distance in R^4.
RobustResult estimate_homography(std::span<const Eigen::Vector2d> x1,
                                 std::span<const Eigen::Vector2d> x2,
                                 const RobustOptions& options = {},
                                 std::span<const float> scores = {});

/// Fundamental matrix constrained to planar motion (see fundamental.hpp): 3-point samples.
RobustResult estimate_planar_fundamental(const Eigen::Matrix3d& K,
                                         std::span<const Eigen::Vector2d> x1,
                                         std::span<const Eigen::Vector2d> x2,
                                         const RobustOptions& options = {},
                                         std::span<const float> scores = {});

const char* to_string(RobustMethod method);
/// Parses "ransac", "msac" or "mapsac"; throws visnav::Error otherwise.
RobustMethod parse_robust_method(const std::string& name);

}  // namespace visnav::vision
