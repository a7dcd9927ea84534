#pragma once
// Run folders: "<base>/<scenario>-<YYYYmmdd-HHMMSS>[-N]", created fresh, never reused.
#include <string>

namespace visnav::io {

/// Creates and returns a new run folder under `base` (created if missing). The scenario name is
/// sanitised to [A-Za-z0-9._-] ("run" if empty). If the time-stamped name exists, "-2", "-3", ...
/// are appended; creation is atomic (mkdir), so concurrent runs never share a folder.
/// visnav::Error naming the path if it cannot be created (unwritable place, base is a file).
std::string make_run_folder(const std::string& base, const std::string& scenario_name);

/// The sanitised form of a name used in file names.
std::string sanitize_file_name(const std::string& name);

}  // namespace visnav::io
