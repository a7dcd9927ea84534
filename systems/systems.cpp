// The one list of systems (declared in visnav/runtime/system.hpp). Adding a system: give its
// folder a `SystemInfo <name>_system()` and add one line below (docs/architecture.md).
#include "systems/epipolar_homing/epipolar_homing.hpp"
#include "systems/fov_path_ibvs/fov_path_ibvs.hpp"
#include "systems/ibvs_colour/ibvs_colour.hpp"
#include "systems/learned_servo/learned_servo.hpp"
#include "systems/pbvs_fov/pbvs_fov.hpp"
#include "systems/pbvs_single_law/pbvs_single_law.hpp"
#include "systems/stereo_exploration/stereo_exploration.hpp"
#include "systems/stereo_mapping/stereo_mapping.hpp"
#include "systems/visual_map/visual_map.hpp"
#include "visnav/runtime/system.hpp"

namespace visnav::runtime {

const std::vector<SystemInfo>& systems() {
  static const std::vector<SystemInfo> all{
      systems::ibvs_colour_system(),    systems::epipolar_homing_system(),
      systems::stereo_mapping_system(), systems::learned_servo_system(),
      systems::fov_path_ibvs_system(),  systems::stereo_exploration_system(),
      systems::pbvs_fov_system(),       systems::pbvs_single_law_system(),
      systems::visual_map_system(),
  };
  return all;
}

}  // namespace visnav::runtime
