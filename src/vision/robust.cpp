#include "visnav/vision/robust.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "detail_errors.hpp"
#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/vision/fundamental.hpp"
#include "visnav/vision/homography.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::vision {
namespace {

constexpr int kMaxSolutions = 3;
using Models = std::array<Eigen::Matrix3d, kMaxSolutions>;

// --- the three problems: minimal solver, least-squares fit, error, refinement ----------------

struct FundamentalProblem {
  static constexpr int kSample = 7;
  static constexpr int kCodim = 1;
  static constexpr double kChi2 = 3.841;  // chi2_0.95 with 1 DOF
  std::span<const Eigen::Vector2d> x1, x2;

  int minimal(const int* idx, Models& out) const {
    std::array<Eigen::Vector2d, 7> a, b;
    for (int i = 0; i < 7; ++i) a[i] = x1[idx[i]], b[i] = x2[idx[i]];
    return seven_point_pixels(a, b, out);
  }
  std::optional<Eigen::Matrix3d> fit(std::span<const Eigen::Vector2d> a,
                                     std::span<const Eigen::Vector2d> b) const {
    return eight_point(a, b);
  }
  struct Eval {
    Eigen::Matrix3d F;
    explicit Eval(const Eigen::Matrix3d& m) : F(m) {}
  };
  double error_sq(const Eval& e, std::size_t i) const {
    return detail::sampson_sq(e.F, x1[i].x(), x1[i].y(), x2[i].x(), x2[i].y());
  }
  // Structure-of-arrays copy of the points for the batched scoring kernel below.
  std::vector<double> ax, ay, bx, by;
  void prepare() {
    const std::size_t n = x1.size();
    ax.resize(n), ay.resize(n), bx.resize(n), by.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      ax[i] = x1[i].x(), ay[i] = x1[i].y(), bx[i] = x2[i].x(), by[i] = x2[i].y();
  }
  // Sampson errors of points [b, e) into out: a branch-free loop over contiguous arrays that the
  // compiler vectorises (degenerate g -> a huge error instead of a branch).
  void errors_sq(const Eval& ev, std::size_t b, std::size_t e, double* out) const {
    const Eigen::Matrix3d& F = ev.F;
    const double f00 = F(0, 0), f01 = F(0, 1), f02 = F(0, 2), f10 = F(1, 0), f11 = F(1, 1),
                 f12 = F(1, 2), f20 = F(2, 0), f21 = F(2, 1), f22 = F(2, 2);
    const double* px = ax.data() + b;
    const double* py = ay.data() + b;
    const double* qx = bx.data() + b;
    const double* qy = by.data() + b;
    const std::size_t n = e - b;
    for (std::size_t i = 0; i < n; ++i) {
      const double a0 = f00 * px[i] + f01 * py[i] + f02;
      const double a1 = f10 * px[i] + f11 * py[i] + f12;
      const double a2 = f20 * px[i] + f21 * py[i] + f22;
      const double b0 = f00 * qx[i] + f10 * qy[i] + f20;
      const double b1 = f01 * qx[i] + f11 * qy[i] + f21;
      const double r = qx[i] * a0 + qy[i] * a1 + a2;
      const double g = a0 * a0 + a1 * a1 + b0 * b0 + b1 * b1 + 1e-300;
      out[i] = r * r / g;
    }
  }
  double tukey_c = 0.0;
  Eigen::Matrix3d refine(const Eigen::Matrix3d& M, std::span<const Eigen::Vector2d> a,
                         std::span<const Eigen::Vector2d> b) const {
    SampsonRefineOptions o;
    o.tukey_c_px = tukey_c;
    // Cost decreases below 1e-6 move the epipoles by far less than their noise.
    o.min_relative_decrease = 1e-6;
    return refine_fundamental_sampson(M, a, b, o);
  }
  bool degenerate_sample(const int*) const { return false; }  // rank test inside the solver
};

inline bool collinear3(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  const double cross = u.x() * v.y() - u.y() * v.x();
  return std::abs(cross) <= 1e-6 * std::max(u.squaredNorm(), v.squaredNorm());
}

struct HomographyProblem {
  static constexpr int kSample = 4;
  static constexpr int kCodim = 2;
  static constexpr double kChi2 = 5.991;
  std::span<const Eigen::Vector2d> x1, x2;

  int minimal(const int* idx, Models& out) const {
    std::array<Eigen::Vector2d, 4> a, b;
    for (int i = 0; i < 4; ++i) a[i] = x1[idx[i]], b[i] = x2[idx[i]];
    auto H = homography_dlt(a, b);
    if (!H) return 0;
    out[0] = *H;
    return 1;
  }
  std::optional<Eigen::Matrix3d> fit(std::span<const Eigen::Vector2d> a,
                                     std::span<const Eigen::Vector2d> b) const {
    return homography_dlt(a, b);
  }
  struct Eval {
    Eigen::Matrix3d H, Hi;
    explicit Eval(const Eigen::Matrix3d& m) : H(m), Hi(m.inverse()) {}
  };
  // Symmetric transfer / 4 ~ squared geometric distance in R^4 (error split over both images).
  double error_sq(const Eval& e, std::size_t i) const {
    return 0.25 * detail::symmetric_sq(e.H, e.Hi, x1[i].x(), x1[i].y(), x2[i].x(), x2[i].y());
  }
  Eigen::Matrix3d refine(const Eigen::Matrix3d& M, std::span<const Eigen::Vector2d> a,
                         std::span<const Eigen::Vector2d> b) const {
    // DLT (algebraic) on the inliers, then LM on the Sampson error (first-order geometric).
    auto H = homography_dlt(a, b);
    return refine_homography_sampson(H ? *H : M, a, b);
  }
  void prepare() {}
  void errors_sq(const Eval& ev, std::size_t b, std::size_t e, double* out) const {
    for (std::size_t i = b; i < e; ++i) out[i - b] = error_sq(ev, i);
  }
  bool degenerate_sample(const int* idx) const {
    for (const auto* pts : {&x1, &x2})
      for (int i = 0; i < 4; ++i) {
        const auto& p = *pts;
        if (collinear3(p[idx[(i + 1) % 4]], p[idx[(i + 2) % 4]], p[idx[(i + 3) % 4]])) return true;
      }
    return false;
  }
};

struct PlanarProblem {
  static constexpr int kSample = 3;
  static constexpr int kCodim = 1;
  static constexpr double kChi2 = 3.841;
  std::span<const Eigen::Vector2d> x1, x2;
  Eigen::Matrix3d K;

  int minimal(const int* idx, Models& out) const {
    std::array<Eigen::Vector2d, 3> a, b;
    for (int i = 0; i < 3; ++i) a[i] = x1[idx[i]], b[i] = x2[idx[i]];
    auto F = planar_motion_fundamental(K, a, b);
    if (!F) return 0;
    out[0] = *F;
    return 1;
  }
  std::optional<Eigen::Matrix3d> fit(std::span<const Eigen::Vector2d> a,
                                     std::span<const Eigen::Vector2d> b) const {
    return planar_motion_fundamental(K, a, b);
  }
  using Eval = FundamentalProblem::Eval;
  double error_sq(const Eval& e, std::size_t i) const {
    return detail::sampson_sq(e.F, x1[i].x(), x1[i].y(), x2[i].x(), x2[i].y());
  }
  Eigen::Matrix3d refine(const Eigen::Matrix3d& M, std::span<const Eigen::Vector2d> a,
                         std::span<const Eigen::Vector2d> b) const {
    auto F = planar_motion_fundamental(K, a, b);
    return F ? *F : M;
  }
  void prepare() {}
  void errors_sq(const Eval& ev, std::size_t b, std::size_t e, double* out) const {
    for (std::size_t i = b; i < e; ++i) out[i - b] = error_sq(ev, i);
  }
  bool degenerate_sample(const int*) const { return false; }
};

// --- scoring ----------------------------------------------------------------------------------

struct Scorer {
  RobustMethod method;
  double t2 = 1.0;         // inlier threshold squared (RANSAC/MSAC), pixels^2
  double sigma2 = 1.0;     // MAPSAC noise variance
  double map_bound = 1.0;  // MAPSAC: cost bound T on e^2 / (2 sigma^2)
  double mask_t2 = 1.0;    // e^2 below this = inlier

  double loss(double e2) const {
    switch (method) {
      case RobustMethod::kRansac:
        return e2 < t2 ? 0.0 : 1.0;
      case RobustMethod::kMsac:
        return std::min(e2, t2) / t2;
      case RobustMethod::kMapsac:
        return std::min(0.5 * e2 / sigma2, map_bound);
    }
    return 0.0;
  }
};

// MAPSAC bound: where the inlier negative log-likelihood, e^2 / (2 sigma^2) - log gamma +
// (c/2) log(2 pi sigma^2), meets the outlier one, c log v - log(1 - gamma) (c = codimension,
// outliers uniform over a range v per dimension). Never below the chi2 95 % threshold.
double map_bound(double gamma, double v, double sigma2, int codim, double chi2) {
  gamma = std::clamp(gamma, 0.05, 0.99);
  const double T = codim * std::log(v) - std::log(1 - gamma) + std::log(gamma) -
                   0.5 * codim * std::log(2 * M_PI * sigma2);
  return std::max(T, 0.5 * chi2);
}

// EM for the mixing weight gamma of the inlier Gaussian / outlier uniform mixture.
// The likelihood ratios are computed once (in place of e2), so each EM step is a division.
double em_gamma(std::vector<double>& e2, double gamma, double v, double sigma2, int codim) {
  const double norm = std::pow(2 * M_PI * sigma2, -0.5 * codim);
  const double p_out = std::pow(v, -codim);
  for (double& e : e2) e = norm * std::exp(-0.5 * e / sigma2) / p_out;  // p_in / p_out
  for (int it = 0; it < 5; ++it) {
    double sum = 0;
    for (double l : e2) sum += gamma * l / (gamma * l + (1 - gamma));
    gamma = std::clamp(sum / static_cast<double>(e2.size()), 0.01, 0.999);
  }
  return gamma;
}

int required_iterations(double inlier_ratio, int sample, double confidence, int max_it) {
  if (inlier_ratio <= 0) return max_it;
  const double w = std::pow(std::min(inlier_ratio, 1.0), sample);
  if (w >= 1.0 - 1e-12) return 1;
  const double k = std::log(1.0 - confidence) / std::log(1.0 - w);
  if (!std::isfinite(k) || k > max_it) return max_it;
  return std::max(1, static_cast<int>(std::ceil(k)));
}

// One robust estimation: the scorer, its buffers and the best model so far, shared by the steps
// of run() (sampling, local optimisation, refinement, the final inlier set).
template <class Problem>
struct RobustSearch {
  static constexpr int m = Problem::kSample;
  static constexpr std::size_t kBlock = 64;
  using Eval = typename Problem::Eval;

  Problem& P;
  const RobustOptions& opt;
  const std::size_t n;
  Scorer sc{};
  double v = 0.0;  // outlier range per dimension (px)
  double gamma = 0.5;
  std::array<double, kBlock> eblk;
  std::vector<Eigen::Vector2d> in1, in2;
  std::vector<double> e2buf;
  Eigen::Matrix3d best = Eigen::Matrix3d::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  int best_inliers = 0;
  bool have = false;

  RobustSearch(Problem& problem, const RobustOptions& options)
      : P(problem), opt(options), n(problem.x1.size()), e2buf(n) {
    const double thr =
        opt.threshold_px > 0 ? opt.threshold_px : std::sqrt(Problem::kChi2) * opt.sigma_px;
    const double sigma =
        opt.threshold_px > 0 ? opt.threshold_px / std::sqrt(Problem::kChi2) : opt.sigma_px;
    sc = {opt.method, thr * thr, sigma * sigma, 0.5 * Problem::kChi2, thr * thr};
    v = opt.outlier_range_px;
    if (v <= 0) {
      Eigen::Vector2d lo = P.x2[0], hi = P.x2[0];
      for (const auto& p : P.x2) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      v = std::max((hi - lo).norm(), 10.0 * thr);
    }
    if (opt.method == RobustMethod::kMapsac) update_map_bound();
    P.prepare();
    in1.reserve(n), in2.reserve(n);
  }

  void update_map_bound() {
    sc.map_bound = map_bound(gamma, v, sc.sigma2, Problem::kCodim, Problem::kChi2);
    sc.mask_t2 = 2.0 * sc.sigma2 * sc.map_bound;
  }

  // Score a model in blocks (batched error kernel, then the loss) with early bail-out after
  // each block once the partial cost exceeds `bound`, the cost of the best model so far: the
  // cost only grows, so such a model can never win (the deterministic core of the bail-out
  // tests of "Randomized RANSAC with T(d,d) test" / "Optimal randomized RANSAC").
  double score(const Eval& ev, double bound, int* inliers) {
    double cost = 0;
    int count = 0;
    for (std::size_t b = 0; b < n; b += kBlock) {
      const std::size_t e = std::min(n, b + kBlock), k = e - b;
      P.errors_sq(ev, b, e, eblk.data());
      double c = 0;
      int cnt = 0;
      switch (sc.method) {
        case RobustMethod::kRansac:
          for (std::size_t i = 0; i < k; ++i) c += eblk[i] < sc.t2 ? 0.0 : 1.0;
          break;
        case RobustMethod::kMsac: {
          const double inv = 1.0 / sc.t2;
          for (std::size_t i = 0; i < k; ++i) c += std::min(eblk[i], sc.t2) * inv;
          break;
        }
        case RobustMethod::kMapsac: {
          const double h = 0.5 / sc.sigma2;
          for (std::size_t i = 0; i < k; ++i) c += std::min(h * eblk[i], sc.map_bound);
          break;
        }
      }
      for (std::size_t i = 0; i < k; ++i) cnt += eblk[i] < sc.mask_t2;
      cost += c;
      count += cnt;
      if (cost > bound) return std::numeric_limits<double>::infinity();
    }
    *inliers = count;
    return cost;
  }

  void gather_inliers(const Eigen::Matrix3d& M, double t2) {
    const Eval ev(M);
    in1.clear(), in2.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (P.error_sq(ev, i) < t2) in1.push_back(P.x1[i]), in2.push_back(P.x2[i]);
  }

  void refresh_gamma(const Eigen::Matrix3d& M) {
    if (opt.method != RobustMethod::kMapsac) return;
    const Eval ev(M);
    for (std::size_t i = 0; i < n; ++i) e2buf[i] = P.error_sq(ev, i);
    gamma = em_gamma(e2buf, gamma, v, sc.sigma2, Problem::kCodim);
    update_map_bound();
  }

  // True if M is the new best.
  bool consider(const Eigen::Matrix3d& M) {
    if (!M.allFinite()) return false;
    const Eval ev(M);
    int count = 0;
    const double c = score(ev, best_cost, &count);
    if (c < best_cost) {
      best_cost = c, best = M, best_inliers = count, have = true;
      return true;
    }
    return false;
  }

  void rescore_best() {
    const Eval ev(best);
    best_cost = score(ev, std::numeric_limits<double>::infinity(), &best_inliers);
  }

  // LO-RANSAC: least squares on the inliers of a new best, repeated while it improves.
  void local_optimise() {
    for (int it = 0; it < 4; ++it) {
      gather_inliers(best, sc.mask_t2);
      if (static_cast<int>(in1.size()) <= m) return;
      const auto M = P.fit(in1, in2);
      if (!M || !consider(*M)) return;
    }
  }

  // Minimal samples until the confidence is reached (within the iteration limits); returns the
  // iterations run.
  int sample(std::span<const float> scores, int& local_optimisations) {
    // Sampling order: by score (PROSAC-like, growing pool) or uniform.
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    const bool prosac = opt.prosac && scores.size() == n;
    if (prosac)
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return scores[a] < scores[b]; });
    const int grow_iterations = std::max(1, opt.max_iterations / 20);
    Rng rng(opt.seed);
    Models models;
    std::array<int, m> idx{};
    int needed = opt.max_iterations;
    int it = 0;
    for (; it < std::min(needed, opt.max_iterations) || it < opt.min_iterations; ++it) {
      if (it >= opt.max_iterations) break;
      int pool = static_cast<int>(n);
      if (prosac) {
        const int start =
            std::min<int>(static_cast<int>(n), std::max(m + 3, static_cast<int>(n) / 5));
        pool = std::min<int>(
            static_cast<int>(n),
            start + static_cast<int>((n - start) * static_cast<std::size_t>(it) / grow_iterations));
      }
      for (int k = 0; k < m; ++k) {
        int c;
        do {
          c = order[rng.index(pool)];
        } while (std::find(idx.begin(), idx.begin() + k, c) != idx.begin() + k);
        idx[k] = c;
      }
      if (P.degenerate_sample(idx.data())) continue;
      const int ns = P.minimal(idx.data(), models);
      bool improved = false;
      for (int s = 0; s < ns; ++s) improved |= consider(models[s]);
      if (improved) needed = after_new_best(local_optimisations);
    }
    return it;
  }

  // A new best from a sample: MAPSAC's mixing weight, local optimisation; returns the iterations
  // now needed.
  int after_new_best(int& local_optimisations) {
    if (opt.method == RobustMethod::kMapsac) {
      refresh_gamma(best);
      rescore_best();
    }
    if (opt.local_optimisation && local_optimisations < 10) {
      ++local_optimisations;
      local_optimise();
    }
    return required_iterations(static_cast<double>(best_inliers) / n, m, opt.confidence,
                               opt.max_iterations);
  }

  void refine() {
    std::size_t previous_band = 0;
    for (int pass = 0; pass < 3; ++pass) {
      // Least squares only on the chi2 95 % band: outliers that happen to fall near their
      // epipolar line have a large leverage on the epipoles; a tight band admits fewer.
      gather_inliers(best, sc.t2);
      if (static_cast<int>(in1.size()) <= m) break;
      if (pass > 0 && in1.size() == previous_band) break;  // same band: converged
      previous_band = in1.size();
      const Eigen::Matrix3d M = P.refine(best, in1, in2);
      if (!M.allFinite()) break;
      const Eval ev(M);
      int count = 0;
      const double c = score(ev, std::numeric_limits<double>::infinity(), &count);
      // The refinement minimises another cost (robust Sampson on the band), so it may raise the
      // bounded sampling cost slightly while improving the geometry; reject only collapses.
      if (count >= best_inliers * 0.9) {
        best = M, best_cost = c, best_inliers = count;
      } else {
        break;
      }
    }
    refresh_gamma(best);
    if (opt.method == RobustMethod::kMapsac) rescore_best();
  }

  // The normalised best model, its inliers and their statistics.
  void finish(RobustResult& res) {
    best /= best.norm();
    const Eval ev(best);
    double sum = 0;
    res.num_inliers = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e2 = P.error_sq(ev, i);
      if (e2 < sc.mask_t2) res.inlier_mask[i] = 1, ++res.num_inliers, sum += e2;
    }
    res.model = best;
    res.cost = best_cost;
    res.threshold_px = std::sqrt(sc.mask_t2);
    res.inlier_ratio =
        opt.method == RobustMethod::kMapsac ? gamma : static_cast<double>(res.num_inliers) / n;
    res.inlier_rms_px = res.num_inliers ? std::sqrt(sum / res.num_inliers) : 0.0;
    res.ok = res.num_inliers >= m;
    res.status = res.ok ? "ok" : "too few inliers";
  }
};

template <class Problem>
RobustResult run(Problem& P, const RobustOptions& opt, std::span<const float> scores) {
  RobustResult res;
  res.status = check_correspondences(P.x1, P.x2, Problem::kSample);
  res.inlier_mask.assign(P.x1.size(), 0);
  if (!res.status.empty()) return res;
  require(opt.confidence > 0 && opt.confidence < 1, "robust: confidence must be in (0, 1), got {}",
          opt.confidence);
  require(opt.sigma_px > 0 || opt.threshold_px > 0, "robust: sigma_px or threshold_px must be > 0");

  RobustSearch<Problem> search(P, opt);
  res.iterations = search.sample(scores, res.local_optimisations);
  if (!search.have) {
    res.status = "failed: no model consistent with the data";
    return res;
  }
  if (opt.refine) search.refine();
  search.finish(res);
  return res;
}

}  // namespace

RobustResult estimate_fundamental(std::span<const Eigen::Vector2d> x1,
                                  std::span<const Eigen::Vector2d> x2, const RobustOptions& options,
                                  std::span<const float> scores) {
  FundamentalProblem P;
  P.x1 = x1;
  P.x2 = x2;
  const double sigma = options.threshold_px > 0 ? options.threshold_px / 1.96 : options.sigma_px;
  // Tukey cut-off 2.5 sigma on the chi2 95 % band (tuned on the synthetic suite, see
  // docs/two-view.md): near-line outliers close to the epipoles are down-weighted.
  P.tukey_c = 2.5 * sigma;
  return run(P, options, scores);
}

RobustResult estimate_homography(std::span<const Eigen::Vector2d> x1,
                                 std::span<const Eigen::Vector2d> x2, const RobustOptions& options,
                                 std::span<const float> scores) {
  HomographyProblem P{x1, x2};
  return run(P, options, scores);
}

RobustResult estimate_planar_fundamental(const Eigen::Matrix3d& K,
                                         std::span<const Eigen::Vector2d> x1,
                                         std::span<const Eigen::Vector2d> x2,
                                         const RobustOptions& options,
                                         std::span<const float> scores) {
  require(K.allFinite() && std::abs(K.determinant()) > 0, "planar F: singular intrinsics");
  PlanarProblem P{x1, x2, K};
  return run(P, options, scores);
}

const char* to_string(RobustMethod method) {
  switch (method) {
    case RobustMethod::kRansac:
      return "ransac";
    case RobustMethod::kMsac:
      return "msac";
    case RobustMethod::kMapsac:
      return "mapsac";
  }
  return "?";
}

RobustMethod parse_robust_method(const std::string& name) {
  if (name == "ransac") return RobustMethod::kRansac;
  if (name == "msac") return RobustMethod::kMsac;
  if (name == "mapsac") return RobustMethod::kMapsac;
  fail("unknown robust method '{}' (expected ransac, msac or mapsac)", name);
}

}  // namespace visnav::vision
