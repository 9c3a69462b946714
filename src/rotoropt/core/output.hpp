// Result files: written atomically (temporary file in the same folder, then rename), never with NaN.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace rotoropt {

// Write `content` to `path` through a temporary file and a rename, so that a reader never sees a
// partial result. Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& content);

// A number for a text table: fixed-point with `decimals` decimals where that shows its value (zero, or
// 10^-decimals <= |x| < 1e7), scientific with `decimals` significant decimals otherwise (1e300 and
// 1e-300 are never written out as hundreds of digits). Never "-0": a value that is zero prints
// unsigned. Right-aligned in `width` characters (0: no padding).
std::string format_number(double x, int decimals, int width = 0);

// A bounded quantity (a fraction, a share) for a table: fixed-point with `decimals` decimals, where
// values too small to show are 0 (unsigned, never "-0.000"); scientific only from 1e7 up.
std::string format_fixed(double x, int decimals, int width = 0);

// A rotating frequency in /rev for a table: "rigid" for a zero-frequency (rigid-body) mode, where
// |ω| < 1e-6 /rev; "divergent" for ω² < 0 (static divergence, the value is then meaningless as a
// frequency); otherwise format_number. Right-aligned in `width`.
std::string format_frequency(double per_rev, int decimals, int width = 0);
inline constexpr double kRigidPerRev = 1e-6;

// Throws std::runtime_error naming the first non-finite number (by JSON pointer) in `j`.
void require_finite(const nlohmann::ordered_json& j, const std::string& where = "");

}  // namespace rotoropt
