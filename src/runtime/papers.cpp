// The papers `visnav reproduce` runs, each defined in src/runtime/papers/<paper>.cpp: its
// experiments (scenarios/paper/<paper>/), the values its figures vary, what it reports, and where
// we differ.
#include "papers/papers.hpp"

namespace visnav::runtime {

const std::vector<Paper>& papers() {
  static const std::vector<Paper> all{learned_paper(), epipolar_paper(), colour_paper(),
                                      pbvs_paper(), stereo_paper()};
  return all;
}

}  // namespace visnav::runtime
