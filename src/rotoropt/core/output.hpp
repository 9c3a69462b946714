// Result files: written atomically (temporary file in the same folder, then rename), never with NaN.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace rotoropt {

// Write `content` to `path` through a temporary file and a rename, so that a reader never sees a
// partial result. Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& content);

// Throws std::runtime_error naming the first non-finite number (by JSON pointer) in `j`.
void require_finite(const nlohmann::ordered_json& j, const std::string& where = "");

}  // namespace rotoropt
