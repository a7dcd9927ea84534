#include "visnav/control/fov_image_plan.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::control {

namespace {

constexpr double kPi = 3.14159265358979323846;

bool is_spiral(FovImageArcKind k) {
  return k == FovImageArcKind::kSpiralT1 || k == FovImageArcKind::kSpiralT2;
}

// T1 keeps the feature on the right edge (bearing -Delta, x = +tan Delta), T2 on the left.
double spiral_edge_x(FovImageArcKind k, double half_fov_rad) {
  return (k == FovImageArcKind::kSpiralT1 ? 1.0 : -1.0) * std::tan(half_fov_rad);
}

// The word's arcs and the junction before each ('*' or '-'); the first has none.
struct WordToken {
  FovImageArcKind kind;
  char junction;
};

std::vector<WordToken> parse_word(const std::string& word) {
  std::vector<WordToken> tokens;
  std::size_t i = 0;
  char junction = '*';
  while (i < word.size()) {
    std::size_t j = word.find_first_of("-*", i);
    if (j == std::string::npos) j = word.size();
    std::string tok = word.substr(i, j - i);
    if (tok.size() > 2 && tok.compare(tok.size() - 2, 2, "_P") == 0) tok.resize(tok.size() - 2);
    FovImageArcKind kind;
    if (tok == "SL") {
      kind = FovImageArcKind::kStraight;
    } else if (tok == "T1") {
      kind = FovImageArcKind::kSpiralT1;
    } else if (tok == "T2") {
      kind = FovImageArcKind::kSpiralT2;
    } else {
      fail("word '{}': '{}' is not SL, T1 or T2", word, tok);
    }
    tokens.push_back({kind, junction});
    if (j < word.size()) {
      junction = word[j];
      require(j + 1 < word.size(), "word '{}' ends with a junction", word);
    }
    i = j + 1;
  }
  require(!tokens.empty(), "empty word");
  return tokens;
}

// Normalised coordinates of the points P[0..N] of the chain of N arcs; z holds P[1..N-1].
struct Chain {
  std::vector<FovImageArcKind> arcs;
  Eigen::Vector2d start, desired;  // normalised
  double omega = 0.0;
  double edge = 0.0;  // tan Delta
  double line_scale = 1.0;
  std::vector<std::pair<int, double>> pins;  // (index into z, value)

  Eigen::Vector2d point(const Eigen::VectorXd& z, std::size_t k) const {
    if (k == 0) return start;
    if (k == arcs.size()) return desired;
    return z.segment<2>(2 * static_cast<Eigen::Index>(k - 1));
  }

  static double log_range(const Eigen::Vector2d& p) {
    // y cos(atan x) = -w / rho: the log of the inverse range, up to the constant ln w.
    return std::log(std::max(std::abs(p.y()), 1e-300) / std::sqrt(1.0 + p.x() * p.x()));
  }

  Eigen::VectorXd residual(const Eigen::VectorXd& z) const {
    std::vector<double> r;
    double turn = 0.0;
    for (std::size_t k = 0; k < arcs.size(); ++k) {
      const Eigen::Vector2d s = point(z, k), e = point(z, k + 1);
      switch (arcs[k]) {
        case FovImageArcKind::kRotation:
          r.push_back(log_range(e) - log_range(s));     // the range is kept: the conic (1.9)
          turn += std::atan(e.x()) - std::atan(s.x());  // (1.10)
          break;
        case FovImageArcKind::kStraight:
          // x / y = b / w, the lateral offset, is kept: the line through the principal point.
          r.push_back(line_scale * (s.x() / s.y() - e.x() / e.y()));
          break;
        case FovImageArcKind::kSpiralT1:
        case FovImageArcKind::kSpiralT2: {
          const double xb = spiral_edge_x(arcs[k], std::atan(edge));
          r.push_back(s.x() - xb);
          r.push_back(e.x() - xb);
          turn +=
              xb * std::log(std::max(std::abs(s.y()), 1e-300) / std::max(std::abs(e.y()), 1e-300));
          break;
        }
      }
    }
    r.push_back(geometry::wrap_angle(turn - omega));
    for (const auto& [i, v] : pins) r.push_back(z[i] - v);
    return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  }
};

int equation_count(const std::vector<FovImageArcKind>& arcs) {
  int n = 1;  // Omega
  for (const auto k : arcs) n += is_spiral(k) ? 2 : 1;
  return n;
}

}  // namespace

const char* to_string(FovImageArcKind kind) {
  switch (kind) {
    case FovImageArcKind::kRotation:
      return "rotation";
    case FovImageArcKind::kStraight:
      return "straight";
    case FovImageArcKind::kSpiralT1:
      return "spiral T1";
    case FovImageArcKind::kSpiralT2:
      return "spiral T2";
  }
  return "unknown";
}

std::vector<FovImageArcKind> fov_word_image_arcs(const std::string& word) {
  std::vector<FovImageArcKind> arcs;
  for (const WordToken& t : parse_word(word)) {
    if (t.junction == '*') arcs.push_back(FovImageArcKind::kRotation);
    arcs.push_back(t.kind);
  }
  arcs.push_back(FovImageArcKind::kRotation);
  return arcs;
}

namespace {

Eigen::Vector2d normalised(const FovImageModel& m, const Eigen::Vector2d& p) {
  return Eigen::Vector2d(p.x() / m.fx, p.y() / m.fy);
}

void require_plan_input(const Eigen::Vector2d& start_px, const Eigen::Vector2d& desired_px,
                        double omega, const FovImagePlanOptions& o) {
  const FovImageModel& m = o.model;
  require(std::isfinite(m.fx) && std::isfinite(m.fy) && m.fx > 0 && m.fy > 0,
          "image plan: focal lengths must be finite and > 0");
  require(std::isfinite(o.half_fov_rad) && o.half_fov_rad > 0 && o.half_fov_rad < kPi / 2,
          "image plan: the half field of view must be in (0, 90) deg");
  require(start_px.allFinite() && desired_px.allFinite() && std::isfinite(omega),
          "image plan: non-finite start, desired image or Omega");
  require(start_px.y() != 0.0 && desired_px.y() != 0.0,
          "image plan: the feature is level with the camera (Y = 0): its range is not seen");
}

// Unknowns the equations leave free are pinned to the reconstruction's switching points (their
// y on spiral ends); returns how many.
int pin_free_unknowns(Chain& c, const std::string& word, const FovImageModel& m,
                      const std::vector<Eigen::Vector2d>& reconstruction) {
  const int n_arcs = static_cast<int>(c.arcs.size());
  const int free = 2 * (n_arcs - 1) - equation_count(c.arcs);
  if (free <= 0) return 0;
  require(static_cast<int>(reconstruction.size()) == n_arcs - 1,
          "image plan: word '{}' leaves {} unknown(s) free; a reconstruction of its {} switching "
          "points is needed",
          word, free, n_arcs - 1);
  for (int k = 0; k < n_arcs - 1 && static_cast<int>(c.pins.size()) < free; ++k)
    if (is_spiral(c.arcs[k])) c.pins.push_back({2 * k + 1, reconstruction[k].y() / m.fy});
  const int pinned = static_cast<int>(c.pins.size());
  require(pinned == free, "image plan: word '{}': cannot pin {} free unknowns", word, free);
  return pinned;
}

// Levenberg-Marquardt with a forward-difference Jacobian (a handful of unknowns); returns the
// cost and adds its iterations to `iterations`.
double solve_chain(const Chain& c, const FovImagePlanOptions& o, Eigen::VectorXd& z,
                   int& iterations) {
  const int n_unknown = static_cast<int>(z.size());
  Eigen::VectorXd r = c.residual(z);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  int it = 0;
  for (; it < o.max_iterations && cost > o.tolerance; ++it) {
    Eigen::MatrixXd J(r.size(), n_unknown);
    for (int j = 0; j < n_unknown; ++j) {
      Eigen::VectorXd zh = z;
      const double h = 1e-8 * std::max(1.0, std::abs(z[j]));
      zh[j] += h;
      J.col(j) = (c.residual(zh) - r) / h;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    while (lambda < 1e12) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * (JtJ.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd z_new = z + A.ldlt().solve(-g);
      const Eigen::VectorXd r_new = c.residual(z_new);
      const double cost_new = r_new.squaredNorm();
      if (std::isfinite(cost_new) && cost_new < cost) {
        improved = cost - cost_new >= 1e-16 * cost;
        z = z_new;
        r = r_new;
        cost = cost_new;
        lambda = std::max(lambda / 3.0, 1e-12);
        break;
      }
      lambda *= 4.0;
    }
    if (!improved) break;
  }
  iterations += it;
  return cost;
}

// The chapter keeps a solution only if the feature stays in the view: every point within
// the plan's edge (the equations also have roots outside it).
bool in_view(const Chain& c, const Eigen::VectorXd& z) {
  for (int k = 0; k < static_cast<int>(z.size()); k += 2)
    if (std::abs(z[k]) > c.edge + 1e-6) return false;
  return true;
}

// From the image alone: points spread from start to desired, spiral ends on their edge.
Eigen::VectorXd image_guess(const Chain& c, double half_fov_rad) {
  const int n_arcs = static_cast<int>(c.arcs.size());
  Eigen::VectorXd z(2 * (n_arcs - 1));
  for (int k = 1; k < n_arcs; ++k) {
    const double s = static_cast<double>(k) / n_arcs;
    Eigen::Vector2d p = (1 - s) * c.start + s * c.desired;
    if (is_spiral(c.arcs[k - 1])) p.x() = spiral_edge_x(c.arcs[k - 1], half_fov_rad);
    if (is_spiral(c.arcs[k])) p.x() = spiral_edge_x(c.arcs[k], half_fov_rad);
    z.segment<2>(2 * (k - 1)) = p;
  }
  for (const auto& [i, v] : c.pins) z[i] = v;
  return z;
}

}  // namespace

FovImagePlanResult solve_fov_image_plan(const std::string& word, const Eigen::Vector2d& start_px,
                                        const Eigen::Vector2d& desired_px, double omega,
                                        const FovImagePlanOptions& o,
                                        const std::vector<Eigen::Vector2d>& reconstruction) {
  const FovImageModel& m = o.model;
  require_plan_input(start_px, desired_px, omega, o);
  Chain c;
  c.arcs = fov_word_image_arcs(word);
  c.start = normalised(m, start_px);
  c.desired = normalised(m, desired_px);
  c.omega = omega;
  c.edge = std::tan(o.half_fov_rad);
  c.line_scale = std::abs(c.start.y());
  const int n_arcs = static_cast<int>(c.arcs.size());

  FovImagePlanResult result;
  result.pinned = pin_free_unknowns(c, word, m, reconstruction);
  Eigen::VectorXd z = image_guess(c, o.half_fov_rad);
  double cost = solve_chain(c, o, z, result.iterations);
  const double accept = std::max(o.tolerance, 1e-14);
  if ((cost > accept || !in_view(c, z)) && static_cast<int>(reconstruction.size()) == n_arcs - 1) {
    // Another root, or none: start from the (scaled) reconstruction, as the chapter does to
    // disambiguate.
    for (int k = 1; k < n_arcs; ++k)
      z.segment<2>(2 * (k - 1)) = normalised(m, reconstruction[static_cast<std::size_t>(k - 1)]);
    cost = solve_chain(c, o, z, result.iterations);
    result.from_reconstruction = true;
  }
  result.residual = std::sqrt(cost);
  result.converged = cost <= accept && in_view(c, z);
  for (int k = 0; k < n_arcs; ++k) {
    const Eigen::Vector2d s = c.point(z, k), e = c.point(z, k + 1);
    result.arcs.push_back({c.arcs[k], {s.x() * m.fx, s.y() * m.fy}, {e.x() * m.fx, e.y() * m.fy}});
  }
  return result;
}

std::vector<Eigen::Vector2d> sample_image_arcs(const std::vector<FovImageArc>& arcs,
                                               const FovImageModel& model, double step_px) {
  require(std::isfinite(step_px) && step_px > 0, "image arcs: the step must be > 0");
  std::vector<Eigen::Vector2d> out;
  for (const FovImageArc& a : arcs) {
    const int n = std::min(100000, 1 + static_cast<int>((a.to - a.from).norm() / step_px));
    for (int i = 0; i <= n; ++i) {
      const double s = static_cast<double>(i) / n;
      Eigen::Vector2d p = (1 - s) * a.from + s * a.to;
      if (a.kind == FovImageArcKind::kRotation) p.y() = rotation_image_y(a.from, p.x(), model);
      out.push_back(p);
    }
  }
  return out;
}

Eigen::Vector2d fov_feature_image(const Eigen::Vector3d& pose, const Eigen::Vector2d& landmark,
                                  const FovImageModel& m) {
  const Eigen::Vector2d d = landmark - pose.head<2>();
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const double a = c * d.x() + s * d.y();   // forward
  const double b = -s * d.x() + c * d.y();  // left
  return {-m.fx * b / a, -m.fy * m.feature_height_m / a};
}

std::vector<Eigen::Vector2d> fov_switching_images(const planning::FovPath& path,
                                                  double start_heading, double goal_heading,
                                                  const Eigen::Vector2d& landmark,
                                                  double half_fov_rad, const FovImageModel& model) {
  const std::vector<WordToken> tokens = parse_word(path.word);
  require(tokens.size() == path.arcs.size(), "path '{}' has {} arcs for {} symbols", path.word,
          path.arcs.size(), tokens.size());
  require(!path.arcs.empty(), "path without arcs");
  auto heading = [&](const planning::FovArc& arc, const Eigen::Vector2d& at) {
    if (arc.kind == planning::FovArcKind::kStraight) {
      const Eigen::Vector2d d =
          arc.forward ? Eigen::Vector2d(arc.to - arc.from) : Eigen::Vector2d(arc.from - arc.to);
      return std::atan2(d.y(), d.x());
    }
    // On a spiral the bearing is +Delta (T2) or -Delta (T1): theta = psi + pi -+ Delta.
    const Eigen::Vector2d r = at - landmark;
    const double sign = arc.kind == planning::FovArcKind::kSpiralT2 ? -1.0 : 1.0;
    return std::atan2(r.y(), r.x()) + kPi + sign * half_fov_rad;
  };
  auto image = [&](const Eigen::Vector2d& p, double th) {
    return fov_feature_image({p.x(), p.y(), th}, landmark, model);
  };
  std::vector<Eigen::Vector2d> out{image(path.arcs.front().from, start_heading)};
  for (std::size_t k = 0; k < path.arcs.size(); ++k) {
    const planning::FovArc& arc = path.arcs[k];
    if (tokens[k].junction == '*') out.push_back(image(arc.from, heading(arc, arc.from)));
    out.push_back(image(arc.to, heading(arc, arc.to)));
  }
  out.push_back(image(path.arcs.back().to, goal_heading));
  return out;
}

}  // namespace visnav::control
