#pragma once
// IBVS along a FOV-optimal path (the chapter's section 1.4.1.2): at the first frame the robot
// plans the shortest FOV-feasible word from what it sees — the feature's image now and in the
// goal image, its known height above the camera, and Omega from the fundamental matrix — solves
// the feature's image position at every switching point (fov_image_plan.hpp, Levenberg-
// Marquardt), then tracks the image path arc by arc with one Lyapunov law per arc:
//   rotation (v = 0, the conic):  V = (X - Xt)^2 / 2,   omega = k_r fx (Xt - X) / (X^2 + fx^2)
//                                 gives dV/dt = -k_r (X - Xt)^2;
//   translation / spiral (the line through the principal point / X constant):
//                                 V = |p - pt|^2 / 2,   (v, omega) = J(p)^-1 pdot*,
//                                 pdot* = -k e min(1, s_max / (k |e|)), e = p - pt,
//                                 gives dV/dt = -k |e|^2 min(...): the feature moves straight
//                                 towards the arc's end in the image, which is the arc's own
//                                 image path (J the image Jacobian of fov_image_paths.hpp).
// Both commands are scaled together into the speed limits (a positive factor keeps dV/dt < 0
// and the image direction); the loop's safety filter then saturates them as for every system.
// Derivation in docs/fov-optimal-paths.md ("Tracking the image path").
#include <Eigen/Core>
#include <string>
#include <vector>

#include "visnav/control/controller.hpp"
#include "visnav/control/fov_image_plan.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/planning/fov_paths.hpp"

namespace visnav::control {

enum class FovIbvsPhase { kPlanning, kRotation, kTranslation, kSpiral, kDone, kNoOmega, kNoPlan };
const char* to_string(FovIbvsPhase phase);

struct FovIbvsGains {
  double rotation = 2.0;             ///< k_r (1/s)
  double image = 1.5;                ///< k (1/s)
  double max_image_speed_px = 40.0;  ///< s_max (px/s)
};

/// omega for a rotation arc (v = 0): X to Xt.
geometry::Twist2 fov_rotation_law(double x, double x_target, const FovIbvsGains& gains,
                                  const FovImageModel& model);
/// (v, omega) for a translation or spiral arc: p to pt straight in the image. Zero when the
/// Jacobian is singular (Y = 0).
geometry::Twist2 fov_image_law(const Eigen::Vector2d& p, const Eigen::Vector2d& target,
                               const FovIbvsGains& gains, const FovImageModel& model);
/// The twist scaled by one positive factor so that |v| <= max_v and |omega| <= max_omega.
geometry::Twist2 scale_into_limits(const geometry::Twist2& u, double max_v, double max_omega);

struct FovIbvsOptions {
  FovImageModel model;                    ///< fx, fy and the feature's known height
  Eigen::Vector2d principal_point{0, 0};  ///< (cx, cy)
  Eigen::Vector2d desired_pixel{0, 0};    ///< the feature in the goal image
  double plan_half_fov_rad = 0.38;        ///< Delta of the plan (a margin inside the camera's)
  FovIbvsGains gains;
  double switch_px = 1.0;           ///< a translation / spiral ends this close to its end point
  double rotation_switch_px = 0.5;  ///< a rotation ends this close to its X
  double convergence_px = 0.5;      ///< final rotation: |X - Xd| below this ...
  int convergence_frames = 5;       ///< ... for this many frames: converged
  double max_v = 0.3;
  double max_omega = 0.8;
  double omega_timeout_s = 3.0;  ///< no Omega this long after the first sight: failed
  /// Omega re-estimated while driving (docs/fov-optimal-paths.md, "Omega along the path"): every
  /// fresh measurement of the perception gives, with the odometry's heading, the goal's heading
  /// in the odometry frame; the consensus of those taken at least replan_min_baseline_m from the
  /// goal they reconstruct is the fused Omega, and when it differs from the plan's (carried to
  /// now by the odometry) by more than replan_omega_rad the path is planned again from the
  /// current image. 0: never re-planned (Omega measured once).
  double replan_omega_rad = 0.005;
  double replan_min_baseline_m = 0.3;
  /// The fusion: the median of the largest set of goal headings within +-this of one of them
  /// (0: the median of all).
  double omega_consensus_rad = 0.03;
};

/// What the controller planned at its first frame, in the start frame of the robot (start at
/// the origin, heading 0): the reconstruction from the image, the path, and the image plan.
struct FovIbvsPlan {
  bool ok = false;
  double omega = 0.0;
  Eigen::Vector2d landmark{0, 0};  ///< the feature (start frame)
  geometry::Pose2 goal;            ///< the goal pose (start frame)
  planning::FovPath path;
  FovImagePlanResult image;
  /// The planned image path (pixel offsets): the image arcs sampled every pixel.
  std::vector<Eigen::Vector2d> planned_image;
};

class FovIbvsController : public Controller {
 public:
  explicit FovIbvsController(FovIbvsOptions options);
  /// Reads the vision::FovFeatureObservation payload; an invalid observation gives a zero twist
  /// and Status::kLost (the loop's lost timeout decides when the run ends).
  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;
  const FovIbvsPlan& plan() const { return plan_; }
  FovIbvsPhase phase() const { return phase_; }
  /// Index of the image arc being tracked (into plan().image.arcs).
  std::size_t arc_index() const { return arc_; }
  /// The plan made at the first frame (plan() is the latest, after re-planning).
  const FovIbvsPlan& first_plan() const { return first_plan_; }
  /// One measurement of Omega while driving, and the re-plans it caused.
  struct OmegaSample {
    double t = 0.0;
    double omega = 0.0;        ///< measured, current view to the goal view
    double odom_theta = 0.0;   ///< the odometry's heading at that frame
    double baseline_m = 0.0;   ///< distance to the goal reconstructed from this measurement
    int inliers = 0;           ///< of F
    bool used = false;         ///< in the fusion (baseline long enough)
  };
  struct Replan {
    double t = 0.0;
    double omega = 0.0;       ///< the fused Omega the new plan used
    double omega_plan = 0.0;  ///< the old plan's Omega carried to now
    std::string word;
    bool ok = false;          ///< false: the new plan failed, the old one kept
  };
  const std::vector<OmegaSample>& omega_samples() const { return samples_; }
  const std::vector<Replan>& replans() const { return replans_; }

  /// The planning step alone (for tests): the plan from the feature now, the desired image and
  /// Omega. visnav::Error from the planner on impossible geometry.
  static FovIbvsPlan make_plan(const Eigen::Vector2d& feature_offset, double omega,
                               const FovIbvsOptions& options);

 private:
  FovIbvsPhase arc_phase() const;
  FovIbvsOptions options_;
  FovIbvsPhase phase_ = FovIbvsPhase::kPlanning;
  FovIbvsPlan plan_, first_plan_;
  double plan_odom_theta_ = 0.0;  ///< the odometry's heading when plan_ was made
  std::vector<OmegaSample> samples_;
  std::vector<Replan> replans_;
  std::size_t arc_ = 0;
  int settled_ = 0;
  double first_seen_ = -1.0;
};

}  // namespace visnav::control
