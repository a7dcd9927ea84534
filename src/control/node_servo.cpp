#include "visnav/control/node_servo.hpp"

namespace visnav::control {

std::string_view to_string(NodeServoPhase phase) {
  switch (phase) {
    case NodeServoPhase::kRetrieval:
      return "retrieval";
    case NodeServoPhase::kServo:
      return "servo";
    case NodeServoPhase::kAtNode:
      return "at-node";
    case NodeServoPhase::kConverged:
      return "converged";
    case NodeServoPhase::kLost:
      return "lost";
  }
  return "unknown";
}

NodeServoController::NodeServoController(const PbvsFovController::Options& law) : law_(law) {
  law_.validate();
}

ControlOutput NodeServoController::step(const vision::Observation& observation,
                                        const estimation::Estimate& estimate, double t) {
  ControlOutput out;
  const auto* m = observation.payload_as<mapping::MapNavigationObservation>();
  if (!m || !m->recognised) {
    // Not yet recognised: stand still while retrieval looks (a real robot might turn to look).
    out.phase = to_string(NodeServoPhase::kRetrieval);
    return out;
  }
  if (!observation.valid || !estimate.valid) {
    out.phase = to_string(NodeServoPhase::kLost);
    out.status = Status::kLost;
    return out;
  }
  if (m->target != target_) {
    PbvsFovController::Options o = law_;
    o.goal = m->target_pose;
    servo_ = std::make_unique<PbvsFovController>(o);
    target_ = m->target;
    ++targets_;
  }
  // The node's own features fill the view: the FOV constraint is checked on none of them here
  // (docs/visual-map.md), so the law runs as law 1 with its dead zone.
  out = servo_->control(estimate.pose, {}, t);
  out.diagnostics.emplace_back("node_target", m->target);
  if (out.status == Status::kConverged) {
    out.phase = to_string(m->target_is_goal ? NodeServoPhase::kConverged : NodeServoPhase::kAtNode);
    if (!m->target_is_goal) out.status = Status::kRunning;
  } else {
    out.phase = to_string(NodeServoPhase::kServo);
  }
  return out;
}

}  // namespace visnav::control
