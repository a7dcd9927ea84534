#pragma once
// Servoing node to node in a hybrid visual map ("from PBVS Towards IBVS", section 1.3.4): the
// PBVS polar law (PbvsFovController) towards the metric pose of the node the map perception
// names as the target (mapping::MapNavigationObservation); a new target restarts the law with
// that node as its goal. Only the goal node ends the run (converged); at an intermediate node the
// robot waits for the perception to move the target on. The pose comes from the loop's estimate
// (the map-frame localisation, see app/visual_map_pipeline.hpp).
#include <memory>

#include "visnav/control/pbvs_fov.hpp"
#include "visnav/mapping/map_navigation.hpp"

namespace visnav::control {

enum class NodeServoPhase { kRetrieval, kServo, kAtNode, kConverged, kLost };
std::string_view to_string(NodeServoPhase phase);

class NodeServoController : public Controller {
 public:
  /// `law`: the PBVS options for every node (its goal is replaced by each target's pose).
  explicit NodeServoController(const PbvsFovController::Options& law);
  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;
  int targets() const { return targets_; }

 private:
  PbvsFovController::Options law_;
  std::unique_ptr<PbvsFovController> servo_;
  int target_ = -1;
  int targets_ = 0;  // target changes
};

}  // namespace visnav::control
