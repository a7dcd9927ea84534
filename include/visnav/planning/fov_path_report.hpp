#pragma once
// The FOV-constrained shortest path as `visnav fov-path` and visnav.fov_path() report it: the
// options from the command's units (degrees) and the JSON summary, one code path for both.
#include <nlohmann/json.hpp>
#include <string_view>

#include "visnav/planning/fov_paths.hpp"

namespace visnav::planning {

/// "SL", "T1" or "T2": an arc's letters in a path's word.
std::string_view to_string(FovArcKind kind);

/// The options of a half field of view given in degrees (the landmark at the origin);
/// visnav::Error unless it lies in (0, 90).
FovPathOptions fov_path_options(double half_fov_deg);

/// What `visnav fov-path --json` prints and writes to fov_path.json: word, region, length_m,
/// half_fov_deg, max_bearing_deg (the landmark's largest bearing along the samples), arcs (kind,
/// from, to, length_m, forward) and samples ([x, y, theta], world frame, theta the heading).
nlohmann::json fov_path_json(const FovPath& path, const FovPathOptions& options);

}  // namespace visnav::planning
