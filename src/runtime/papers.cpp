// The papers `visnav reproduce` runs, each defined in src/runtime/papers/<paper>.cpp: its
// experiments (scenarios/paper/<paper>/), the values its figures vary, what it reports, and where
// we differ. Not yet here: the PBVS-towards-IBVS chapter and the KSU-IMR learned servo (issue 25).
#include "papers/papers.hpp"

namespace visnav::runtime {

const std::vector<Paper>& papers() {
  static const std::vector<Paper> all{colour_paper(), epipolar_paper(), stereo_paper()};
  return all;
}

}  // namespace visnav::runtime
