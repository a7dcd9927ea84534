#pragma once
// System `pbvs-single-law`: the PBVS pipeline of systems/pbvs_fov/ with the field-of-view
// switching off, law (1.7) alone (the paper's comparison in section 1.3: it lets the features
// leave the view). Its scenario is scenarios/pbvs-single-law.yaml, its test in pbvs_fov_test.cpp.
#include "systems/runtime_names.hpp"

namespace visnav::systems {

SystemInfo pbvs_single_law_system();

}  // namespace visnav::systems
