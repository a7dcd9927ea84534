#pragma once
// Scenario world description -> simulator world.
#include "visnav/app/scenario.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::app {

sim::World build_world(const WorldConfig& config);

}  // namespace visnav::app
