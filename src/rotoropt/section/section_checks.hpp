// Plausibility of the sections a case's elements end up with (docs/input.md, "Plausibility"): the checks
// that need the section model (the product of a property and a design scale, a box beam's mass and
// stiffnesses), made on the initial design and on the designs the [design_variables] bounds allow.
//
// Data flow one way: input reads and checks what the case file alone decides (input/plausibility.hpp);
// these checks build on it. input::find_implausible (and so input::read_case) still runs them, through
// the hook input::register_section_check, which design.cpp fills before main: the input stage never
// includes a section header.
#pragma once

#include <optional>

#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/plausibility.hpp"

namespace rotoropt::section {

// The first implausible section of the case's initial design, element by element: the c.g. offset on
// the chord and within km2, the polar radius of gyration, mass and stiffnesses within their ranges, a
// box beam within the airfoil; then the effective Lock number. `chord` is c/R.
std::optional<input::Implausible> find_implausible_section(const input::CaseInput& c, double chord);

// The first problem of the design-variable selection given the rest of the case:
// input::find_bad_design_selection, then the sections the bounds allow (each free variable at each
// bound with the others at their initial values; all at their lower, then at their upper bounds).
// section::DesignSpace always checks it.
std::optional<input::Implausible> find_bad_design_variable(const input::CaseInput& c);

// The section checks of input::find_implausible, in its order: find_implausible_section, then (when the
// case has a [design_variables] table) find_bad_design_variable. The function design.cpp registers.
std::optional<input::Implausible> find_implausible_sections(const input::CaseInput& c);

}  // namespace rotoropt::section
