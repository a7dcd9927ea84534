// The one list of systems (see visnav/app/system.hpp). Adding a system: write its pipeline file
// with a `SystemInfo <name>_system()` and add one line below.
#include <algorithm>

#include "visnav/app/epipolar_pipeline.hpp"
#include "visnav/app/fov_path_ibvs_pipeline.hpp"
#include "visnav/app/ibvs_pipeline.hpp"
#include "visnav/app/learned_servo_pipeline.hpp"
#include "visnav/app/pbvs_pipeline.hpp"
#include "visnav/app/stereo_exploration_pipeline.hpp"
#include "visnav/app/stereo_mapping_pipeline.hpp"
#include "visnav/app/system.hpp"
#include "visnav/app/visual_map_pipeline.hpp"
#include "visnav/core/error.hpp"

namespace visnav::app {

const std::vector<SystemInfo>& systems() {
  static const std::vector<SystemInfo> all{
      ibvs_colour_system(),
      epipolar_homing_system(),
      stereo_mapping_system(),
      learned_servo_system(),
      fov_path_ibvs_system(),
      stereo_exploration_system(),
      pbvs_fov_system(),
      pbvs_single_law_system(),
      visual_map_system(),
  };
  return all;
}

const SystemInfo& find_system(const std::string& name, const std::string& where) {
  const auto& all = systems();
  const auto it =
      std::find_if(all.begin(), all.end(), [&](const SystemInfo& s) { return s.name == name; });
  if (it != all.end()) return *it;
  std::vector<std::string> names;
  for (const auto& s : all) names.push_back(s.name);
  fail("{}system '{}' is not one of: {}", where.empty() ? "" : where + ": ", name,
       fmt::join(names, ", "));
}

}  // namespace visnav::app
