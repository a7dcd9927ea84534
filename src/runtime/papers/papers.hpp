#pragma once
// One function per paper that `visnav reproduce` runs (src/runtime/papers/<paper>.cpp), listed
// in src/runtime/papers.cpp in the order of ../shared/seeds/README.md.
#include "visnav/runtime/reproduce.hpp"

namespace visnav::runtime {

Paper learned_paper();
Paper epipolar_paper();
Paper colour_paper();
Paper pbvs_paper();
Paper stereo_paper();

}  // namespace visnav::runtime
