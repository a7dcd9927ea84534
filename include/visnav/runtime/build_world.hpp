#pragma once
// Scenario world description -> simulator world; the scenario's camera -> render options.
#include "visnav/runtime/scenario.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::runtime {

sim::World build_world(const WorldConfig& config);

/// How the simulated camera renders (supersampling, noise, mipmaps), as the scenario says.
sim::RenderOptions render_options(const CameraConfig& camera);

}  // namespace visnav::runtime
