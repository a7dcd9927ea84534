#include "systems/pbvs_single_law/pbvs_single_law.hpp"

#include "systems/pbvs_fov/pbvs_fov.hpp"

namespace visnav::systems {

SystemInfo pbvs_single_law_system() { return pbvs_system(/*switching=*/false); }

}  // namespace visnav::systems
