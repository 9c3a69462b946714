// A case file with another design (the optimizer's optimum.toml): the original file's text, its order,
// comments, blank lines and formatting kept, with only the design values edited — the per-element
// [design] keys of the six design variables (section/design.hpp), and for a box beam the
// [blade.boxbeam] dimensions b_s, h_s, t_b, t_h (plus, when they change, the baseline_ keys that keep
// the initial spar as m0 and I_b of Eq. 6). The file loads as it is in `modes`, `analyze`,
// `sensitivity` and `optimize`, and `diff` against the input shows the design change alone.
//
// Each value is written as the shortest decimal that reads back as the same double (always a TOML
// float), and a free variable within kBoundRoundOff of the width of its bound interval from a bound
// is written as that bound (the optimizers end on an active bound to within round-off, 1e-13 say,
// and `m_ns = 2.8e-13` would read as if the bound were not reached). A value that does not change
// keeps its text; a uniform value written as one number becomes an array in its place when the new
// design is not uniform; a key the file lets default is added at the end of its table when its value
// changes. The edit is checked by parsing it again: every other value is that of the input and every
// design value that of D (std::logic_error, a bug in rotoropt, otherwise).
#pragma once

#include <Eigen/Core>
#include <string>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::input {

// A free design variable this close to a bound, in units of its bound interval (upper - lower), is
// written as the bound: far above the round-off of the optimizers' scaled variables (1e-13), far
// below any change of the design they resolve (ftol_rel 1e-3; the constraints' 1e-6 margins).
inline constexpr double kBoundRoundOff = 1e-9;

// `toml_text` is the case file that `c` was read from (name for messages); `header` becomes the
// file's first comment lines. Throws InputError if the text does not parse, std::invalid_argument if D
// does not have six finite entries per element of `c` or the text is not that of `c`.
std::string case_with_design(const std::string& toml_text, const std::string& name, const CaseInput& c,
                             const Eigen::VectorXd& D, const std::string& header);

}  // namespace rotoropt::input
