#include "visnav/ros/step_record.hpp"

#include "visnav/vision/epipolar_perception.hpp"

namespace visnav::ros1 {

StepView step_view(const runtime::StepRecord& rec) {
  StepView v;
  v.t = rec.t;
  v.frame = rec.frame;
  v.odometry = rec.odometry;
  v.commanded = rec.commanded;
  v.true_pose = rec.true_pose;
  v.watchdog = rec.watchdog;
  v.stage_ms = rec.stage_ms;
  if (const vision::Observation* obs = rec.observation) {
    v.observation_valid = obs->valid;
    v.perception_status = obs->status;
    v.perception_diagnostics = obs->diagnostics;
    if (obs->valid) {
      v.points = obs->points;
      v.depths = obs->depths;
      if (const auto* e = obs->payload_as<vision::EpipolarObservation>(); e && e->epipoles_ok)
        v.epipole_u = e->e_c_u;
    }
  } else {
    v.perception_status = "no observation";
  }
  if (const control::ControlOutput* c = rec.control) {
    v.phase = std::string(c->phase);
    v.status = std::string(control::to_string(c->status));
    v.control_diagnostics = c->diagnostics;
  }
  return v;
}

}  // namespace visnav::ros1
