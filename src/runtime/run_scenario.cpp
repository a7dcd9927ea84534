#include "visnav/runtime/run_scenario.hpp"

#include "visnav/runtime/simulation.hpp"

namespace visnav::runtime {

RunScenarioResult run_scenario(const Scenario& scenario, const RunScenarioOptions& options) {
  Simulation sim(scenario, options);
  while (sim.observe()) sim.act();
  return sim.finish();
}

}  // namespace visnav::runtime
