#include "visnav/planning/fov_path_report.hpp"

#include <cmath>
#include <numbers>

#include "visnav/core/error.hpp"

namespace visnav::planning {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

std::string_view to_string(FovArcKind kind) {
  switch (kind) {
    case FovArcKind::kStraight:
      return "SL";
    case FovArcKind::kSpiralT1:
      return "T1";
    case FovArcKind::kSpiralT2:
      return "T2";
  }
  return "?";
}

FovPathOptions fov_path_options(double half_fov_deg) {
  require(std::isfinite(half_fov_deg) && half_fov_deg > 0.0 && half_fov_deg < 90.0,
          "--half-fov-deg must be in (0, 90), got {}", half_fov_deg);
  FovPathOptions o;
  o.half_fov_rad = half_fov_deg * kDeg;
  return o;
}

nlohmann::json fov_path_json(const FovPath& p, const FovPathOptions& o) {
  nlohmann::json arcs = nlohmann::json::array(), samples = nlohmann::json::array();
  for (const FovArc& a : p.arcs) {
    arcs.push_back({{"kind", to_string(a.kind)},
                    {"from", {a.from.x(), a.from.y()}},
                    {"to", {a.to.x(), a.to.y()}},
                    {"length_m", a.length},
                    {"forward", a.forward}});
  }
  for (const Eigen::Vector3d& s : p.samples) samples.push_back({s.x(), s.y(), s.z()});
  return {{"word", p.word},
          {"region", p.region},
          {"length_m", p.length_m},
          {"half_fov_deg", o.half_fov_rad / kDeg},
          {"max_bearing_deg", max_feature_bearing(p.samples, o.landmark) / kDeg},
          {"arcs", arcs},
          {"samples", samples}};
}

}  // namespace visnav::planning
