// Plausibility of a parsed case: the checks that involve more than one key (offsets and radii of
// gyration against the chord, the section properties each element ends up with, a degenerate
// articulated root) and the size of the problem (memory and work). The single-key ranges are in the
// schema (case_input.cpp); docs/input.md gives every range with its reason.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include "rotoropt/input/case_input.hpp"

namespace rotoropt::input {

// Ranges shared by the schema and the element checks (nondimensional, docs/model.md §1).
inline constexpr std::pair<double, double> kMassRange{0.01, 100.0};   // m / m0
inline constexpr std::pair<double, double> kBendingRange{1e-5, 1.0};  // EI/(m0 Ω² R⁴), GJ likewise
inline constexpr std::pair<double, double> kAxialRange{1.0, 1e7};     // EA/(m0 Ω² R²)
inline constexpr std::pair<double, double> kChordRange{0.01, 0.25};   // c/R
inline constexpr std::pair<double, double> kLockRange{1.0, 20.0};     // γ
inline constexpr int kMaxBladeElements = 50;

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

// The first implausible value of the case, or nothing (`memory_budget` in bytes).
std::optional<Implausible> find_implausible(const CaseInput& c, double memory_budget);
std::optional<Implausible> find_implausible(const CaseInput& c);

// The first problem of the design-variable selection given the rest of the case: a selection of
// elements made for another mesh (`--elements`), an initial value of a free variable outside its
// bounds, box-beam wall bounds that allow 2 t_b >= h_s or 2 t_h >= b_s. find_implausible includes it
// when the case has a [design_variables] table; section::DesignSpace always checks it.
std::optional<Implausible> find_bad_design_variable(const CaseInput& c);

// Throws InputError "<file>: <key>: <problem>" for the first implausible value.
void check_plausible(const CaseInput& c);

}  // namespace rotoropt::input
