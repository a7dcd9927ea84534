#pragma once
// Shortest paths of a unicycle whose camera must keep one feature in view (half field of view
// Delta), after Bhattacharya, Murrieta-Cid and Hutchinson (T-RO 2007) and Salaris et al. (IROS
// 2008); derivations in docs/fov-optimal-paths.md.
//
// The camera looks along the robot's heading theta and the robot may drive forward or backward,
// so a path is feasible when, wherever it moves, its tangent line makes at most Delta with the line
// to the feature; rotations on the spot ("*") cost nothing. Extremals: SL (straight line), T1 and
// T2 (logarithmic spirals with the feature on the right / left edge of the view, bearing -Delta /
// +Delta), and "*". In polar coordinates (rho, psi) about the feature, with u = ln rho:
//   T2: psi = c - u tan(Delta)  (counter-clockwise while approaching the feature)
//   T1: psi = c + u tan(Delta)  (clockwise while approaching)
// and a spiral arc between radii rho1, rho2 is |rho1 - rho2| / cos(Delta) long.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace visnav::planning {

enum class FovArcKind { kStraight, kSpiralT1, kSpiralT2 };

/// One arc of a path; rotations on the spot sit between arcs (a heading jump in the samples).
struct FovArc {
  FovArcKind kind = FovArcKind::kStraight;
  Eigen::Vector2d from{0, 0};
  Eigen::Vector2d to{0, 0};
  double length = 0.0;
  bool forward = true;  ///< the robot moves along its heading (towards the feature)
};

struct FovPathOptions {
  double half_fov_rad = 0.5235987755982988;  ///< Delta, in (0, pi/2)
  Eigen::Vector2d landmark{0, 0};            ///< the feature, world frame
  double sample_step_m = 0.005;              ///< spacing of the position samples
  double rotation_step_rad = 0.02;           ///< heading spacing of samples on a rotation
};

struct FovPath {
  /// Word over {SL, T1, T2, *}: "-" a smooth junction, "*" a rotation on the spot, "_P" the
  /// spiral through the goal. E.g. "SL", "T2-SL", "SL-T1_P", "T1*T2_P", "SL-T1*T2_P".
  std::string word;
  /// Region of the chapter's partition (I, I', II, II', III, III', IV, V, VI, VII), in the frame
  /// where the feature is at the origin and the goal on the +x axis (unprimed: II, III, V, VII
  /// lie at psi > 0, i.e. to the left looking from the feature to the goal). "VIII" / "VIII'"
  /// (word SL-T1*T2-SL / SL-T2*T1-SL) is not in the chapter: found shorter behind the feature,
  /// where the infimum |Q| + |P| is approached by paths swinging round the feature ever closer.
  /// "T1_P" / "T2_P": the start lies on that spiral. Other degenerate words: "other".
  std::string region;
  double length_m = 0.0;
  std::vector<FovArc> arcs;
  /// [x, y, theta] in the world frame, theta the camera heading: at most sample_step_m apart
  /// along the path, plus samples every rotation_step_rad on each rotation on the spot.
  std::vector<Eigen::Vector3d> samples;
};

/// The shortest FOV-feasible path from `start` to `goal` (any start and final heading: rotations
/// are free). visnav::Error for Delta outside (0, pi/2), non-finite input, start or goal at the
/// landmark, and when no path stays 1e-7 x range off the landmark (views narrower than ~6 deg,
/// start behind the landmark) or the path would need more than 5e6 samples.
FovPath shortest_fov_path(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                          const FovPathOptions& options);

/// Every candidate word the synthesis compares (SL, SL-T_P, T-SL, T*T_P, SL-T*T_P, T*T-SL,
/// SL-T*T-SL, each side), feasible ones only, shortest first; the first is shortest_fov_path().
std::vector<FovPath> fov_path_candidates(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                         const FovPathOptions& options);

/// Length of a logarithmic spiral arc of characteristic angle +-Delta between radii rho1, rho2.
double spiral_arc_length(double rho1, double rho2, double half_fov_rad);

/// True when the straight segment a-b keeps the feature (at `landmark`) within +-Delta of the
/// camera heading, driving forward or backward. Exact: along a line the angle to the feature
/// changes monotonically, so both ends on the same side (approaching / receding) suffice.
bool straight_segment_in_fov(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                             const Eigen::Vector2d& landmark, double half_fov_rad);

/// Largest |bearing| of the landmark seen from the samples' poses (radians).
double max_feature_bearing(const std::vector<Eigen::Vector3d>& samples,
                           const Eigen::Vector2d& landmark);

/// The partition's boundary curves for drawing (world frame, polylines): L1_P, L2_P (half-lines,
/// clipped at `extent` from the landmark), C1_P, C2_P (arcs through landmark and goal), T1_P, T2_P
/// (spirals through the goal, radii within [rho_P / 50, extent]).
struct FovPartitionCurve {
  std::string name;
  std::vector<Eigen::Vector2d> points;
};
std::vector<FovPartitionCurve> fov_partition_curves(const Eigen::Vector2d& goal,
                                                    const FovPathOptions& options, double extent);

}  // namespace visnav::planning
