#include "visnav/geometry/pose2.hpp"

namespace visnav::geometry {

Pose2 integrate_arc(const Pose2& s, const Twist2& tw, double dt) {
  const double dth = tw.omega * dt;
  const double c = std::cos(s.theta), sn = std::sin(s.theta);
  double dx, dy;  // displacement in the start frame
  if (std::abs(dth) < 1e-9) {
    // Second-order series of the arc, exact to rounding for tiny turns.
    dx = tw.v * dt * (1.0 - dth * dth / 6.0);
    dy = tw.v * dt * dth / 2.0;
  } else {
    const double r = tw.v / tw.omega;
    dx = r * std::sin(dth);
    dy = r * (1.0 - std::cos(dth));
  }
  return {s.x + c * dx - sn * dy, s.y + sn * dx + c * dy, wrap_angle(s.theta + dth)};
}

double position_distance(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

double heading_distance(const Pose2& a, const Pose2& b) {
  return std::abs(wrap_angle(a.theta - b.theta));
}

}  // namespace visnav::geometry
