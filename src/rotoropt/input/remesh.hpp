// Re-meshing a case with N equal elements (the `--elements N` option).
#pragma once

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::input {

// The same blade with `elements` equal elements. Per-element data (design, box-beam dimensions)
// must be uniform to be carried over; otherwise InputError names the key that is not.
CaseInput with_elements(const CaseInput& c, int elements);

}  // namespace rotoropt::input
