// Plausibility of a parsed case: the checks that involve more than one key (offsets and radii of
// gyration against the chord, a degenerate articulated root, the design-variable selection) and the
// size of the problem (memory and work). The single-key ranges are in the schema (case_input.cpp,
// case_schema_analysis.cpp); the checks of the section properties each element ends up with need the
// section model and are in section/section_checks.hpp, registered here (register_section_check).
// docs/input.md gives every range with its reason.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::input {

// Ranges shared by the schema and the element checks (nondimensional, docs/model.md §1).
inline constexpr std::pair<double, double> kMassRange{0.01, 100.0};       // m / m0
inline constexpr std::pair<double, double> kBendingRange{1e-5, 1.0};      // EI/(m0 Ω² R⁴), GJ likewise
inline constexpr std::pair<double, double> kHingeSpringRange{0.0, 10.0};  // per rad / (m0 Ω² R³)
inline constexpr std::pair<double, double> kLagDamperRange{0.0, 1.0};     // per rad/s / (m0 Ω R³)
// With [analysis] plausibility = "idealized": the upper end of the bending, torsion, hinge-spring and
// lag-damper ranges (a near-rigid blade, EI = 100 and a lag spring of 50, is how a rigid-blade
// theory is checked against the elastic code).
inline constexpr double kIdealizedMax = 1e3;
inline constexpr std::pair<double, double> kAxialRange{1.0, 1e7};    // EA/(m0 Ω² R²)
inline constexpr std::pair<double, double> kChordRange{0.01, 0.25};  // c/R
inline constexpr std::pair<double, double> kLockRange{1.0, 20.0};    // γ
inline constexpr int kMaxBladeElements = 50;
inline constexpr double kDefaultChord = 0.055;  // c/R used without [aero] (section::SectionModel)

// The ranges in effect for a plausibility setting: EIy, EIz, GJ (also as products with the design
// scales, and a box beam's results); flap_spring and lag_spring; lag_damper.
std::pair<double, double> bending_range(Plausibility p);
std::pair<double, double> hinge_spring_range(Plausibility p);
std::pair<double, double> lag_damper_range(Plausibility p);

// The one line the output gives for a case whose ranges are widened, or nothing (the default).
// "plausibility: idealized (stiffness and hinge ranges widened to 1e3; docs/input.md)"
std::optional<std::string> plausibility_notice(const CaseInput& c);

// One implausible value: the dotted key (with "[i]" for an array element) and the problem.
struct Implausible {
  std::string key;
  std::string problem;
};

// What the analysis of a case will hold and do, estimated from its size keys.
struct ProblemSize {
  double response_unknowns = 0;  // modes × time_elements × time_order + trim unknowns
  double structure_dofs = 0;     // beam degrees of freedom of the modes eigenproblem
  double memory_bytes = 0;       // peak, for the largest dense matrices
  // Estimated run time of each stage, seconds (refused above analysis.max_run_seconds).
  double modes_seconds = 0, response_seconds = 0, stability_seconds = 0;
  double seconds() const { return modes_seconds + response_seconds + stability_seconds; }
};
ProblemSize estimate_size(const CaseInput& c);

// The memory a case may use: half the machine's physical memory, at most 16 GiB.
double memory_budget_bytes();

// The checks that need the section model (section/section_checks.hpp). The section stage registers
// its function before main (section/design.cpp), so that the input stage runs it without depending
// on the section stage; without one, find_implausible throws std::logic_error (a program that reads
// cases without linking the section stage is a bug, never a case admitted unchecked).
using SectionCheck = std::optional<Implausible> (*)(const CaseInput&);
void register_section_check(SectionCheck check);

// The first implausible value of the case, or nothing (`memory_budget` in bytes): the problem size,
// the articulated root, the solidity, the offsets and radii against the chord, then the registered
// section check (the sections of the elements and, with a [design_variables] table, the designs its
// bounds allow: section::find_implausible_sections).
std::optional<Implausible> find_implausible(const CaseInput& c, double memory_budget);
std::optional<Implausible> find_implausible(const CaseInput& c);

// The first problem of the design-variable selection that the case alone decides: a selection of
// elements made for another mesh (`--elements`), an initial value of a free variable outside its
// bounds, box-beam wall bounds that allow 2 t_b >= h_s or 2 t_h >= b_s. section::find_bad_design_variable
// adds the sections the bounds allow.
std::optional<Implausible> find_bad_design_selection(const CaseInput& c);

// Throws InputError "<file>: <key>: <problem>" for the first implausible value.
void check_plausible(const CaseInput& c);

}  // namespace rotoropt::input
