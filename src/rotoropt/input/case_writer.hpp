// A case file with another design (issue 12: the optimizer's optimum.toml): the original file's TOML
// with the per-element [design] arrays, and for a box beam the [blade.boxbeam] dimensions, replaced by
// those of a full design vector D (six per element, section/design.hpp). Everything else is kept, so
// the file loads as it is in `modes`, `analyze`, `sensitivity` and `optimize`.
#pragma once

#include <Eigen/Core>
#include <string>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::input {

// `toml_text` is the case file that `c` was read from (name for messages); `header` becomes the
// file's first comment lines. Throws InputError if the text does not parse, std::invalid_argument if D
// does not have six entries per element of `c`.
std::string case_with_design(const std::string& toml_text, const std::string& name, const CaseInput& c,
                             const Eigen::VectorXd& D, const std::string& header);

}  // namespace rotoropt::input
