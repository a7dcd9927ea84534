#include "visnav/planning/fov_paths.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>

#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Paths keep at least this fraction of the larger of |Q|, |P| from the feature. Behind the
// feature the infimum |Q| + |P| is only approached by swings round it ever closer; the bound
// keeps those paths finite (within ~1e-7 of the infimum) and the bearings of their samples
// meaningful in double precision. A view narrower than about 6 degrees cannot swing round the
// feature within it (that takes radii shrinking by exp(pi / tan(Delta))): no path is found then.
constexpr double kMinRange = 1e-7;
// Sampling beyond this many samples is refused (a narrow view can make the optimum huge).
constexpr double kMaxSamples = 5e6;

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// Everything below works in the canonical frame: feature at the origin, goal on the +x axis.
// s = +1 is the T2 family (feature on the left edge, psi = c - u tan(Delta)), s = -1 is T1.
struct Piece {
  bool spiral = false;
  int s = 0;
  Vector2d a{0, 0}, b{0, 0};
  double ua = 0.0, ub = 0.0, psia = 0.0;  // spiral: log radii and unwrapped angle at a
};

struct Candidate {
  std::string word, region;
  std::vector<Piece> pieces;
  double length = kInf;
};

struct Geometry {
  double delta, t, cos_delta;
  double min_radius;  // kMinRange x the larger of |Q|, |P|: no arc comes closer to the feature
};

Vector2d polar(double u, double psi) {
  return std::exp(u) * Vector2d(std::cos(psi), std::sin(psi));
}

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

Piece spiral_piece(int s, double ua, double psia, double ub, const Geometry& g) {
  Piece p;
  p.spiral = true;
  p.s = s;
  p.ua = ua;
  p.ub = ub;
  p.psia = psia;
  p.a = polar(ua, psia);
  p.b = polar(ub, psia - s * g.t * (ub - ua));
  return p;
}

Piece straight_piece(const Vector2d& a, const Vector2d& b) {
  Piece p;
  p.a = a;
  p.b = b;
  return p;
}

double piece_length(const Piece& p, const Geometry& g) {
  return p.spiral ? std::abs(std::exp(p.ua) - std::exp(p.ub)) / g.cos_delta : (p.b - p.a).norm();
}

// The camera heading on a spiral of family s at polar angle psi: the feature at bearing s*Delta.
double spiral_heading(int s, double psi, double delta) { return psi + kPi - s * delta; }

struct Join {
  double u = 0.0, psi = 0.0, length = kInf;
};

// Q on the spiral of family s1, then a rotation and the spiral of family -s1 through P: the
// junction on the 2*pi-branch that minimises the length (which depends on the radii only).
Join spiral_spiral(const Vector2d& q, const Vector2d& p, int s1, const Geometry& g) {
  const double uq = std::log(q.norm()), up = std::log(p.norm());
  const double psq = std::atan2(q.y(), q.x()), psp = std::atan2(p.y(), p.x());
  Join best;
  // The length grows with the junction's distance (in u) from the midpoint of u_Q and u_P,
  // which the branch k* = (psi_Q - psi_P) / 2 pi hits: only the branches next to it matter.
  const int k0 = static_cast<int>(std::floor((psq - psp) / (2.0 * kPi)));
  for (int k = k0 - 1; k <= k0 + 2; ++k) {
    const double u = 0.5 * (uq + up) + s1 * (psq - psp - 2.0 * kPi * k) / (2.0 * g.t);
    if (!(std::abs(u - 0.5 * (uq + up)) < 60.0)) continue;  // radii beyond e^+-60: useless
    if (u < std::log(g.min_radius)) continue;
    const double r = std::exp(u);
    const double len = (std::abs(q.norm() - r) + std::abs(r - p.norm())) / g.cos_delta;
    if (len < best.length) best = {u, psq - s1 * g.t * (u - uq), len};
  }
  return best;
}

std::vector<Piece> spiral_spiral_pieces(const Vector2d& q, const Vector2d& p, int s1, const Join& j,
                                        const Geometry& g) {
  const double uq = std::log(q.norm()), up = std::log(p.norm());
  return {spiral_piece(s1, uq, std::atan2(q.y(), q.x()), j.u, g),
          spiral_piece(-s1, j.u, j.psi, up, g)};
}

// SL from a, tangent at R to the spiral of family s through b, then that spiral to b. The
// tangency points are the roots of cross(heading(R), a - R) along the spiral (sampled in u,
// finely enough to see every turn, then bisected); the feasible shortest wins.
Candidate straight_then_spiral(const Vector2d& a, const Vector2d& b, int s, const Geometry& g) {
  const double ub = std::log(b.norm()), psb = std::atan2(b.y(), b.x());
  const double scale = std::max(a.norm(), b.norm());
  const double u_lo = std::log(g.min_radius);
  const double u_hi = std::log(scale / std::sin(g.delta) * 1.01 + scale);
  const double du = std::min(2e-3, 2.0 * kPi / g.t / 60.0);
  auto point = [&](double u) { return polar(u, psb - s * g.t * (u - ub)); };
  auto f = [&](double u) {
    const Vector2d r = point(u);
    const double th = spiral_heading(s, psb - s * g.t * (u - ub), g.delta);
    return cross(Vector2d(std::cos(th), std::sin(th)), a - r) / r.norm();
  };
  Candidate best;
  double u0 = u_lo, f0 = f(u0);
  const int n = static_cast<int>(std::ceil((u_hi - u_lo) / du));
  for (int i = 1; i <= n; ++i) {
    const double u1 = u_lo + (u_hi - u_lo) * i / n, f1 = f(u1);
    if ((f0 <= 0.0) != (f1 <= 0.0)) {
      double lo = u0, hi = u1, flo = f0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi), fm = f(mid);
        if ((fm <= 0.0) == (flo <= 0.0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      const double ur = 0.5 * (lo + hi);
      const Vector2d r = point(ur);
      if (straight_segment_in_fov(a, r, Vector2d::Zero(), g.delta + 1e-7)) {
        Candidate c;
        c.pieces = {straight_piece(a, r), spiral_piece(s, ur, psb - s * g.t * (ur - ub), ub, g)};
        c.length = (r - a).norm() + std::abs(r.norm() - b.norm()) / g.cos_delta;
        if (c.length < best.length) best = c;
      }
    }
    u0 = u1;
    f0 = f1;
  }
  return best;
}

// The points R where an approaching SL from a ends tangent to a spiral (the cone's edge): the
// two circles through the feature and a of radius |a| / (2 sin Delta) (inscribed angle
// pi - Delta), parametrised by side and angle.
struct Tangency {
  Vector2d a;
  Vector2d centre[2];
  double radius;
};

Tangency tangency_circles(const Vector2d& a, const Geometry& g) {
  const double r = a.norm() / (2.0 * std::sin(g.delta));
  const double h = std::sqrt(std::max(0.0, r * r - 0.25 * a.squaredNorm()));
  const Vector2d n = Vector2d(-a.y(), a.x()).normalized();
  return {a, {0.5 * a - h * n, 0.5 * a + h * n}, r};
}

// The tangency point at (side, phi) when the SL a -> R is feasible and R is on family s.
std::optional<Vector2d> tangency(const Tangency& c, int side, double phi, int s,
                                 const Geometry& g) {
  const Vector2d r1 = c.centre[side] + c.radius * Vector2d(std::cos(phi), std::sin(phi));
  if (r1.norm() < g.min_radius || (r1 - c.a).norm() < 1e-9 * c.a.norm()) {
    return std::nullopt;
  }
  const Vector2d d = (r1 - c.a).normalized();
  if (d.dot(-r1) <= 0.0) return std::nullopt;  // only an approaching SL ends on the cone's edge
  const double beta = wrap(std::atan2(-r1.y(), -r1.x()) - std::atan2(d.y(), d.x()));
  if ((beta > 0 ? 1 : -1) != s) return std::nullopt;
  if (!straight_segment_in_fov(c.a, r1, Vector2d::Zero(), g.delta + 1e-7)) return std::nullopt;
  return r1;
}

// Golden-section refinement of f on [lo, hi] (an infinite value, i.e. infeasible, steers it
// back); returns the better of `start` and the refined point.
template <typename F>
double golden(F&& f, double start, double lo, double hi) {
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 50; ++it) {
    const double m1 = hi - gr * (hi - lo), m2 = lo + gr * (hi - lo);
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double mid = 0.5 * (lo + hi);
  return f(mid) < f(start) ? mid : start;
}

// SL from a, tangent at R1 to a spiral of family s, a rotation, the spiral of family -s and, if
// `final_straight`, a receding SL leaving that spiral tangentially at R3 for b (else the spiral
// runs through b). R3 is a tangency point seen from b (the path reversed). Dense search over the
// tangency circles, then golden-section refinement, coordinate-wise.
Candidate straight_spiral_spiral(const Vector2d& a, const Vector2d& b, int s, bool final_straight,
                                 const Geometry& g) {
  const Tangency ca = tangency_circles(a, g), cb = tangency_circles(b, g);
  const int n = final_straight ? 180 : 1440;
  const double step = 2.0 * kPi / n;
  Candidate best;
  struct Param {
    int side;
    double phi;
  };
  auto eval = [&](const Param& p1, const Param& p3, Candidate* out) {
    const auto r1 = tangency(ca, p1.side, p1.phi, s, g);
    if (!r1) return kInf;
    Vector2d r3 = b;
    if (final_straight) {
      const auto t3 = tangency(cb, p3.side, p3.phi, -s, g);
      if (!t3) return kInf;
      r3 = *t3;
    }
    const Join j = spiral_spiral(*r1, r3, s, g);
    const double len = (*r1 - a).norm() + j.length + (b - r3).norm();
    if (out != nullptr && len < out->length) {
      out->length = len;
      out->pieces = {straight_piece(a, *r1)};
      for (const Piece& x : spiral_spiral_pieces(*r1, r3, s, j, g)) out->pieces.push_back(x);
      if (final_straight) out->pieces.push_back(straight_piece(r3, b));
    }
    return len;
  };
  // Candidate angles where each end is feasible at all (prunes the pair search).
  auto feasible = [&](const Tangency& c, int fam) {
    std::vector<Param> out;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n; ++i) {
        if (tangency(c, side, step * i, fam, g)) out.push_back({side, step * i});
      }
    }
    return out;
  };
  const std::vector<Param> ends1 = feasible(ca, s);
  const std::vector<Param> ends3 = final_straight ? feasible(cb, -s) : std::vector<Param>{{0, 0}};
  Param b1{0, 0}, b3{0, 0};
  double best_len = kInf;
  for (const Param& p1 : ends1) {
    for (const Param& p3 : ends3) {
      const double len = eval(p1, p3, nullptr);
      if (len < best_len) {
        best_len = len;
        b1 = p1;
        b3 = p3;
      }
    }
  }
  if (best_len == kInf) return best;
  for (int round = 0; round < (final_straight ? 6 : 1); ++round) {
    const double w = step * std::pow(0.5, round);
    b1.phi = golden(
        [&](double x) {
          return eval({b1.side, x}, b3, nullptr);
        },
        b1.phi, b1.phi - w, b1.phi + w);
    if (final_straight) {
      b3.phi = golden(
          [&](double x) {
            return eval(b1, {b3.side, x}, nullptr);
          },
          b3.phi, b3.phi - w, b3.phi + w);
    }
  }
  eval(b1, b3, &best);
  return best;
}

// Reverses a path's pieces (spirals keep their family; their start angle is recomputed).
Candidate reverse_path(const Candidate& c, const Geometry& g) {
  Candidate r = c;
  std::reverse(r.pieces.begin(), r.pieces.end());
  for (Piece& p : r.pieces) {
    if (p.spiral) {
      const double psib = p.psia - p.s * g.t * (p.ub - p.ua);
      p = spiral_piece(p.s, p.ub, psib, p.ua, g);
    } else {
      std::swap(p.a, p.b);
    }
  }
  return r;
}

const char* family(int s) { return s > 0 ? "T2" : "T1"; }

// Camera heading on a piece (canonical frame): at log radius u on a spiral, at fraction u of a
// straight piece (forward when approaching the feature, else backward).
double piece_heading(const Piece& p, double u_or_frac, const Geometry& g) {
  if (p.spiral) return spiral_heading(p.s, p.psia - p.s * g.t * (u_or_frac - p.ua), g.delta);
  const Vector2d d = p.b - p.a;
  const Vector2d at = p.a + u_or_frac * d;
  return d.dot(-at) >= 0.0 ? std::atan2(d.y(), d.x()) : std::atan2(-d.y(), -d.x());
}

// Drops zero-length arcs, then names the word from the arcs that remain ("-" where the heading
// is continuous, "*" where the robot turns on the spot, "_P" when it ends on a spiral, which then
// passes through the goal) and the region from the word.
void name(Candidate& c, const Vector2d& q, const Vector2d& p, const Geometry& g) {
  const double tiny = 1e-9 * std::max(q.norm(), p.norm());
  std::erase_if(c.pieces, [&](const Piece& x) { return piece_length(x, g) <= tiny; });
  c.word.clear();
  for (std::size_t i = 0; i < c.pieces.size(); ++i) {
    const Piece& x = c.pieces[i];
    if (i > 0) {
      const Piece& prev = c.pieces[i - 1];
      const double end = piece_heading(prev, prev.spiral ? prev.ub : 0.5, g);
      const double begin = piece_heading(x, x.spiral ? x.ua : 0.5, g);
      c.word += std::abs(wrap(begin - end)) < 1e-6 ? "-" : "*";
    }
    c.word += x.spiral ? family(x.s) : "SL";
  }
  if (!c.pieces.empty() && c.pieces.back().spiral) c.word += "_P";
  static const std::map<std::string, std::string> kRegions = {
      {"SL-T1_P", "III"},      {"SL-T2_P", "III'"},     {"T2-SL", "II"},       {"T1-SL", "II'"},
      {"T1*T2_P", "V"},        {"T2*T1_P", "IV"},       {"SL-T1*T2_P", "VII"}, {"SL-T2*T1_P", "VI"},
      {"T1*T2-SL", "II"},      {"T2*T1-SL", "II'"},     {"T1_P", "T1_P"},      {"T2_P", "T2_P"},
      {"SL-T1*T2-SL", "VIII"}, {"SL-T2*T1-SL", "VIII'"}};
  if (c.word == "SL") {
    c.region = (p - q).dot(-q) > 0.0 ? "I" : "I'";
  } else {
    const auto it = kRegions.find(c.word);
    c.region = it == kRegions.end() ? "other" : it->second;
  }
}

std::vector<Candidate> candidates(const Vector2d& q, const Vector2d& p, const Geometry& g) {
  std::vector<Candidate> out;
  if (straight_segment_in_fov(q, p, Vector2d::Zero(), g.delta)) {
    Candidate c;
    c.pieces = {straight_piece(q, p)};
    c.length = (p - q).norm();
    out.push_back(c);
  }
  for (int s = -1; s <= 1; s += 2) {
    Candidate c = straight_then_spiral(q, p, s, g);
    out.push_back(c);

    c = reverse_path(straight_then_spiral(p, q, s, g), g);
    out.push_back(c);

    const Join j = spiral_spiral(q, p, s, g);
    c = Candidate{};
    c.pieces = spiral_spiral_pieces(q, p, s, j, g);
    c.length = j.length;
    out.push_back(c);

    out.push_back(straight_spiral_spiral(q, p, s, false, g));
    // Reversed SL-T(s)*T(-s)_Q from the goal: Q on T(-s), rotation, T(s), SL to the goal.
    out.push_back(reverse_path(straight_spiral_spiral(p, q, s, false, g), g));
    out.push_back(straight_spiral_spiral(q, p, s, true, g));
  }
  std::erase_if(out, [](const Candidate& c) { return !(c.length < kInf); });
  for (Candidate& c : out) name(c, q, p, g);
  std::stable_sort(out.begin(), out.end(),
                   [](const Candidate& x, const Candidate& y) { return x.length < y.length; });
  // A search that stops a hair short of an arc vanishing ties with the shorter word: of the
  // candidates within 1e-7 of the best length, the one with the fewest arcs goes first.
  const double tie = 1e-7 * std::max(1.0, out.empty() ? 0.0 : out.front().length);
  for (std::size_t i = 1; i < out.size() && out[i].length - out[0].length <= tie; ++i) {
    if (out[i].pieces.size() < out[0].pieces.size()) std::swap(out[0], out[i]);
  }
  // Words that lost a zero-length arc coincide with another candidate: keep one of each.
  std::vector<Candidate> unique;
  for (const Candidate& c : out) {
    if (std::none_of(unique.begin(), unique.end(),
                     [&](const Candidate& u) { return u.word == c.word; })) {
      unique.push_back(c);
    }
  }
  return unique;
}

struct Frame {
  Vector2d origin;
  double angle;
  Vector3d to_world(const Vector2d& p, double theta) const {
    const double c = std::cos(angle), s = std::sin(angle);
    return {origin.x() + c * p.x() - s * p.y(), origin.y() + s * p.x() + c * p.y(),
            wrap(theta + angle)};
  }
};

FovPath to_path(const Candidate& c, const Frame& f, const Geometry& g, const FovPathOptions& o) {
  FovPath path;
  path.word = c.word;
  path.region = c.region;
  path.length_m = 0.0;
  std::vector<std::pair<Vector2d, double>> pts;  // canonical position, heading
  auto push = [&](const Vector2d& x, double th) {
    if (!pts.empty()) {
      const Vector2d& xp = pts.back().first;
      const double thp = pts.back().second;
      const double dth = wrap(th - thp);
      if ((x - xp).norm() < 1e-12 && std::abs(dth) > 1e-9) {
        // A rotation on the spot: turn through the feature's side, keeping it in view.
        const double bearing0 = wrap(std::atan2(-x.y(), -x.x()) - thp);
        const double bearing1 = wrap(std::atan2(-x.y(), -x.x()) - th);
        const int n =
            static_cast<int>(std::ceil(std::abs(bearing1 - bearing0) / o.rotation_step_rad));
        for (int i = 1; i < n; ++i) {
          const double b = bearing0 + (bearing1 - bearing0) * i / n;
          pts.emplace_back(x, std::atan2(-x.y(), -x.x()) - b);
        }
      }
    }
    pts.emplace_back(x, th);
  };
  for (const Piece& p : c.pieces) {
    const double len = piece_length(p, g);
    path.length_m += len;
    FovArc arc;
    arc.kind = !p.spiral ? FovArcKind::kStraight
                         : (p.s > 0 ? FovArcKind::kSpiralT2 : FovArcKind::kSpiralT1);
    arc.from = f.to_world(p.a, 0).head<2>();
    arc.to = f.to_world(p.b, 0).head<2>();
    arc.length = len;
    arc.forward = p.spiral ? p.ub < p.ua : (p.b - p.a).dot(-p.a) > 0.0;
    path.arcs.push_back(arc);
    const int n = std::max(1, static_cast<int>(std::ceil(len / o.sample_step_m)));
    for (int i = 0; i <= n; ++i) {
      const double frac = static_cast<double>(i) / n;
      if (p.spiral) {
        // Uniform in radius = uniform in arc length on a log spiral.
        const double r = std::exp(p.ua) + frac * (std::exp(p.ub) - std::exp(p.ua));
        const double u = std::log(r), psi = p.psia - p.s * g.t * (u - p.ua);
        push(polar(u, psi), piece_heading(p, u, g));
      } else {
        push(p.a + frac * (p.b - p.a), piece_heading(p, std::min(frac, 1.0 - 1e-12), g));
      }
    }
  }
  for (const auto& [x, th] : pts) path.samples.push_back(f.to_world(x, th));
  return path;
}

void validate(const Vector2d& start, const Vector2d& goal, const FovPathOptions& o) {
  require(std::isfinite(o.half_fov_rad) && o.half_fov_rad > 0.0 && o.half_fov_rad < kPi / 2,
          "half field of view must be in (0, 90) degrees, got {} deg", o.half_fov_rad * 180 / kPi);
  require(start.allFinite() && goal.allFinite() && o.landmark.allFinite(),
          "start, goal and landmark must be finite");
  require(std::isfinite(o.sample_step_m) && o.sample_step_m > 0.0, "sample step must be > 0");
  require(std::isfinite(o.rotation_step_rad) && o.rotation_step_rad > 0.0,
          "rotation step must be > 0");
  require((goal - o.landmark).norm() > 1e-9, "the goal is at the landmark");
  require((start - o.landmark).norm() > 1e-9, "the start is at the landmark");
}

std::vector<FovPath> synthesise(const Vector2d& start, const Vector2d& goal,
                                const FovPathOptions& o, bool all) {
  validate(start, goal, o);
  const Vector2d rel = goal - o.landmark;
  const Frame f{o.landmark, std::atan2(rel.y(), rel.x())};
  const double c = std::cos(f.angle), s = std::sin(f.angle);
  const Vector2d sr = start - o.landmark;
  const Vector2d q(c * sr.x() + s * sr.y(), -s * sr.x() + c * sr.y());
  const Vector2d p(rel.norm(), 0.0);
  const Geometry g{o.half_fov_rad, std::tan(o.half_fov_rad), std::cos(o.half_fov_rad),
                   kMinRange * std::max(q.norm(), p.norm())};
  std::vector<FovPath> out;
  if ((q - p).norm() < 1e-12) {
    FovPath here{.word = "*", .region = "P", .length_m = 0.0, .arcs = {}, .samples = {}};
    here.samples.push_back(f.to_world(p, kPi));
    out.push_back(here);
    return out;
  }
  const std::vector<Candidate> found = candidates(q, p, g);
  require(!found.empty(),
          "no path keeps the landmark in a {:.3g} deg half view from ({}, {}) while staying "
          "{:.0e} x range away from it: the view is too narrow to go round the landmark",
          o.half_fov_rad / kPi * 180, start.x(), start.y(), kMinRange);
  for (const Candidate& cand : found) {
    const double samples = cand.length / o.sample_step_m;
    if (samples > kMaxSamples) {
      require(all || !out.empty(),
              "the shortest path is {:.4g} m long: more than {:.0e} samples at {} m", cand.length,
              kMaxSamples, o.sample_step_m);
      continue;
    }
    out.push_back(to_path(cand, f, g, o));
    if (!all) break;
  }
  return out;
}

}  // namespace

double spiral_arc_length(double rho1, double rho2, double half_fov_rad) {
  return std::abs(rho1 - rho2) / std::cos(half_fov_rad);
}

bool straight_segment_in_fov(const Vector2d& a, const Vector2d& b, const Vector2d& landmark,
                             double half_fov_rad) {
  const Vector2d d = b - a;
  if (d.norm() < 1e-15) return true;
  const Vector2d ra = landmark - a, rb = landmark - b;
  if (ra.norm() < 1e-15 || rb.norm() < 1e-15) return false;
  const double ca = d.dot(ra) / (d.norm() * ra.norm()), cb = d.dot(rb) / (d.norm() * rb.norm());
  const double k = std::cos(std::min(half_fov_rad, kPi / 2));
  return (ca >= k && cb >= k) || (ca <= -k && cb <= -k);
}

double max_feature_bearing(const std::vector<Vector3d>& samples, const Vector2d& landmark) {
  double m = 0.0;
  for (const Vector3d& s : samples) {
    const double b = wrap(std::atan2(landmark.y() - s.y(), landmark.x() - s.x()) - s.z());
    m = std::max(m, std::abs(b));
  }
  return m;
}

FovPath shortest_fov_path(const Vector2d& start, const Vector2d& goal,
                          const FovPathOptions& options) {
  return synthesise(start, goal, options, false).front();
}

std::vector<FovPath> fov_path_candidates(const Vector2d& start, const Vector2d& goal,
                                         const FovPathOptions& options) {
  return synthesise(start, goal, options, true);
}

std::vector<FovPartitionCurve> fov_partition_curves(const Vector2d& goal, const FovPathOptions& o,
                                                    double extent) {
  validate(goal + (goal - o.landmark), goal, o);  // a start beyond the goal: always valid
  const Vector2d rel = goal - o.landmark;
  const Frame f{o.landmark, std::atan2(rel.y(), rel.x())};
  const double rp = rel.norm(), d = o.half_fov_rad, t = std::tan(d);
  auto world = [&](const Vector2d& p) { return Vector2d(f.to_world(p, 0).head<2>()); };
  std::vector<FovPartitionCurve> out;
  for (int side = 1; side >= -1; side -= 2) {
    FovPartitionCurve l{side > 0 ? "L1_P" : "L2_P", {}};
    const Vector2d dir(std::cos(side * d), std::sin(side * d));
    l.points = {world(Vector2d(rp, 0)), world(Vector2d(rp, 0) + (extent - rp) * dir)};
    out.push_back(l);
  }
  const double r = rp / (2.0 * std::sin(d)), h = 0.5 * rp / std::tan(d);
  for (int side = -1; side <= 1; side += 2) {
    // C1_P (below the axis, bounds II') and C2_P (above, bounds II): minor arcs, inscribed angle
    // pi - Delta; the circle's centre lies on the other side of the axis.
    FovPartitionCurve c{side < 0 ? "C1_P" : "C2_P", {}};
    const Vector2d centre(0.5 * rp, -side * h);
    const double a0 = std::atan2(-centre.y(), -centre.x());
    const double a1 = std::atan2(-centre.y(), rp - centre.x());
    for (int i = 0; i <= 100; ++i) {
      const double a = a1 + (a0 - a1) * i / 100.0;
      c.points.push_back(world(centre + r * Vector2d(std::cos(a), std::sin(a))));
    }
    out.push_back(c);
  }
  for (int s = -1; s <= 1; s += 2) {
    FovPartitionCurve c{s < 0 ? "T1_P" : "T2_P", {}};
    const double u0 = std::log(rp / 50.0), u1 = std::log(extent), up = std::log(rp);
    for (int i = 0; i <= 600; ++i) {
      const double u = u0 + (u1 - u0) * i / 600.0;
      c.points.push_back(world(polar(u, -s * t * (u - up))));
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace visnav::planning
