#pragma once
// A system is built on the runtime: its scenario, its registry entry (SystemInfo, SystemParts),
// the pipeline base classes and the run log. Inside visnav::systems those names are used
// unqualified; this header is the one place that says so (system headers are not installed).
#include "visnav/runtime/pipeline.hpp"
#include "visnav/runtime/run_log.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/system.hpp"

namespace visnav::systems {
using namespace visnav::runtime;  // NOLINT(google-build-using-namespace)
}  // namespace visnav::systems
