#pragma once
// Where trained models are kept between runs, so a fresh clone needs no model file and the first
// run trains the one it needs: $VISNAV_CACHE_DIR, else $XDG_CACHE_HOME/visnav, else
// ~/.cache/visnav, else the temporary folder's visnav-cache.
#include <filesystem>
#include <string>

#include "visnav/learning/mlp.hpp"

namespace visnav::learning {

std::filesystem::path model_cache_dir();

/// Saves `mlp` at `path` (its folder created) under a temporary name and renames it, so a
/// concurrent run never reads half a file; visnav::Error if it cannot.
void store_model(const Mlp& mlp, const std::string& path);

}  // namespace visnav::learning
