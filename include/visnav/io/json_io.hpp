#pragma once
// Atomic file writes for run folders: content goes to a temporary file in the same directory,
// which is then renamed over the target, so a reader (or a crash) never sees a half-written file.
#include <nlohmann/json.hpp>
#include <string>

namespace visnav::io {

/// Writes `content` to `path` atomically (temp file + rename). visnav::Error naming the path if
/// the directory does not exist or is not writable.
void write_text_file_atomic(const std::string& path, const std::string& content);

/// Writes `value` as pretty JSON (`indent` spaces, trailing newline) atomically. Non-finite
/// numbers become null (JSON has no NaN).
void write_json_file(const std::string& path, const nlohmann::json& value, int indent = 2);

/// Reads a JSON file; visnav::Error naming the file for a missing file or a parse error.
nlohmann::json read_json_file(const std::string& path);

/// Reads a whole file as bytes; visnav::Error naming the file if it cannot be read.
std::string read_file_bytes(const std::string& path);

}  // namespace visnav::io
