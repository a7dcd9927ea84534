#pragma once
// The feature's image path for a planned FOV-optimal word (the chapter's section 1.4.1.2): the
// image position of the feature at every switching point, solved by Levenberg-Marquardt from the
// image alone — the start and desired feature positions and Omega, the heading change between
// the two views — as the chapter does. Derivation in docs/fov-optimal-paths.md ("The
// intermediate image positions"). Pixel offsets from the principal point, as in
// fov_image_paths.hpp.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "visnav/control/fov_image_paths.hpp"
#include "visnav/planning/fov_paths.hpp"

namespace visnav::control {

/// What the feature does in the image along one arc: a rotation on the spot (the conic (1.9)),
/// a translation (the line through the principal point (1.11)), a spiral (X constant).
enum class FovImageArcKind { kRotation, kStraight, kSpiralT1, kSpiralT2 };
const char* to_string(FovImageArcKind kind);

struct FovImageArc {
  FovImageArcKind kind = FovImageArcKind::kRotation;
  Eigen::Vector2d from{0, 0};  ///< feature at the start of the arc (pixel offsets)
  Eigen::Vector2d to{0, 0};    ///< ... and at its end
};

/// The arcs of a word in the image, rotations included: one before the first arc, one at each
/// '*', one after the last ("SL-T1_P" -> rotation, straight, T1, rotation). visnav::Error for a
/// word that is not over {SL, T1, T2} with '-' / '*' junctions.
std::vector<FovImageArcKind> fov_word_image_arcs(const std::string& word);

struct FovImagePlanOptions {
  FovImageModel model;
  double half_fov_rad = 0.5235987755982988;  ///< Delta of the plan: spirals keep X = -+fx tan
  int max_iterations = 200;
  double tolerance = 1e-12;  ///< on the squared residual norm
};

struct FovImagePlanResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  ///< final residual norm (normalised image units and radians)
  /// Unknowns the image equations leave free (the chapter: "for each Iy4 there exists a valid
  /// image path"): pinned to the reconstruction's values, Y at the ends of the first ones'
  /// spirals. 0 for SL, SL-T_P, T-SL, T*T_P.
  int pinned = 0;
  /// The image-only start guess led to no root inside the view and the LM was started again
  /// from the reconstruction.
  bool from_reconstruction = false;
  std::vector<FovImageArc> arcs;
};

/// Solves the image positions at the switching points of `word` from the start and desired
/// feature positions and Omega (heading change from the start view to the desired one, radians).
/// Unknowns: the feature after each rotation and at the end of each arc; equations: each
/// rotation keeps Y cos(atan(X/fx)) (the range), each translation Y/X (the lateral offset), each
/// spiral X = -+fx tan(Delta) at both ends, and the heading changes sum to Omega:
///   sum over rotations [atan(X_end/fx) - atan(X_start/fx)] + sum over spirals X/fx ln(Y_s/Y_e).
/// `reconstruction`: the switching points of a (scaled) 3-D reconstruction, in the order of the
/// unknowns (fov_switching_images without its first and last point); used to pin the free
/// unknowns (required then) and as a second start guess. The first start guess is the image
/// alone: points interpolated from start to desired, spiral points on their edge; when it ends
/// in no root or a root with the feature outside the plan's view (|X| > fx tan Delta), the LM
/// starts again from the reconstruction. Converged: a root inside the view. visnav::Error on a
/// bad word or input.
FovImagePlanResult solve_fov_image_plan(const std::string& word, const Eigen::Vector2d& start_px,
                                        const Eigen::Vector2d& desired_px, double omega,
                                        const FovImagePlanOptions& options,
                                        const std::vector<Eigen::Vector2d>& reconstruction = {});

/// The image path of the arcs, sampled at most `step_px` apart: conics on rotations (1.9),
/// straight segments on translations and spirals.
std::vector<Eigen::Vector2d> sample_image_arcs(const std::vector<FovImageArc>& arcs,
                                               const FovImageModel& model, double step_px = 1.0);

/// The feature's image (pixel offsets) at the switching poses of a planned path, from the robot's
/// start heading to its goal heading: the start, then for each rotation its end and for each arc
/// its end (smooth junctions shared), then the desired image. Same indexing as the arcs of
/// solve_fov_image_plan: point k + 1 ends arc k. The camera is on the rotation axis looking along
/// the heading (FovImageModel).
std::vector<Eigen::Vector2d> fov_switching_images(const planning::FovPath& path,
                                                  double start_heading, double goal_heading,
                                                  const Eigen::Vector2d& landmark,
                                                  double half_fov_rad, const FovImageModel& model);

/// The feature's image (pixel offsets) seen from pose (x, y, theta) (same camera).
Eigen::Vector2d fov_feature_image(const Eigen::Vector3d& pose, const Eigen::Vector2d& landmark,
                                  const FovImageModel& model);

}  // namespace visnav::control
