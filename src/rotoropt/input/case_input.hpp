// Case input: the TOML case file, parsed and validated into plain data (docs/model.md §1 units).
// Stage 1 of the pipeline: nothing here knows about the later stages' algorithms.
// Every key is documented in docs/input.md.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rotoropt::input {

enum class RootType { hingeless, articulated };
enum class SectionKind { generic, boxbeam };
// pitt_peters: three dynamic inflow states (aero/pitt_peters.hpp); its mean is the trim's λ.
enum class InflowModel { uniform, drees, pitt_peters };
enum class ReverseFlowModel { linear, sign };
enum class TrimType { propulsive, wind_tunnel, prescribed };
// Which plausibility ranges apply (docs/input.md, "Plausibility"): those of real rotors, or, for the
// idealised blades of verification studies (a near-rigid articulated blade), widened stiffness and
// hinge ranges (input/plausibility.hpp).
enum class Plausibility { real, idealized };

// The frame of the stability stage (docs/model.md §7): one blade in its rotating frame, or all N_b
// blades in multiblade (Coleman) coordinates, the fixed frame.
enum class StabilityCoordinates { blade, multiblade };

// A spanwise distribution: one value (uniform) or values at the blade's `station`s, linear in between.
struct Distribution {
  std::vector<double> values;  // size 1: uniform; otherwise one per station
};

struct RotorInput {
  int blades = 4;
  double hub_offset = 0.0;   // e/R
  double precone_deg = 0.0;  // β_p
  RootType root = RootType::hingeless;
  double flap_spring = 0.0;  // articulated: moment per radian / (m0 Ω² R³)
  double lag_spring = 0.0;
  double lag_damper = 0.0;  // articulated: moment per rad/s / (m0 Ω R³)
};

// [blade.properties]: the baseline (structural) section, nondimensional.
struct BladeProperties {
  std::vector<double> station;  // fractions of blade length, root 0 .. tip 1 (empty if all uniform)
  Distribution mass, EIy, EIz, GJ, EA, km1, km2, kA, eg, eA, twist_deg;
};

// [blade.boxbeam]: single-cell box spar (Table 2, Eq. 16-18), dimensional (in, psi, lb/in^3, rpm).
struct BoxBeamInput {
  std::vector<double> b_s, h_s, t_b, t_h;  // per element (broadcast from a number), in
  // The baseline spar that defines m0 and I_b (Eq. 6), when it is not b_s, h_s, t_b, t_h themselves:
  // rotoropt optimize writes it into optimum.toml, so that the optimum keeps the initial blade's units.
  std::vector<double> baseline_b_s, baseline_h_s, baseline_t_b, baseline_t_h;  // empty: the above
  double youngs_modulus_psi = 0.0;                                             // E
  double shear_modulus_psi = 0.0;                                              // G
  double weight_density_lb_in3 = 0.0;                                          // ρ g
  double rotor_speed_rpm = 0.0;                                                // Ω
  double radius_in = 0.0;                                                      // R
};

// [design]: per-element values of the paper's design variables (docs/model.md §8), the initial design.
struct DesignInput {
  std::vector<double> m_ns;       // non-structural mass / m0
  std::vector<double> y_ns;       // its chordwise offset ahead of the elastic axis / c
  std::vector<double> y0;         // chordwise c.g. offset of the structural section / c (generic)
  std::vector<double> EIy_scale;  // EI_y / EI_y^0 (generic)
  std::vector<double> EIz_scale;
  std::vector<double> GJ_scale;
};

// [design_variables]: which of the six per-element design variables are free, on which elements, and
// their side constraints (docs/model.md §8, docs/input.md). Always filled: without the table every variable
// of the section kind is free on every element, with the default bounds.
inline constexpr int kDesignPerElement = 6;
using DesignVariableNames = std::array<const char*, kDesignPerElement>;
// The six per-element variables in the order of the design vector D (section/design.hpp).
const DesignVariableNames& design_variable_names(SectionKind kind);
// Default bounds (docs/model.md §8; box-beam t_b upper bound: docs/input.md).
const std::array<double, kDesignPerElement>& default_lower_bounds(SectionKind kind);
const std::array<double, kDesignPerElement>& default_upper_bounds(SectionKind kind);

struct DesignVariablesInput {
  bool given = false;           // the case has a [design_variables] table (then it is checked on reading)
  bool elements_given = false;  // design_variables.elements was given: it refers to `mesh_elements`
  int mesh_elements = 0;        // blade.elements when the case was read
  std::vector<int> variables;   // which of the six (0..5, index into design_variable_names), ascending
  std::vector<int> elements;    // as given, counted from 1 at the root, ascending; empty: all (free_elements)
  std::array<double, kDesignPerElement> lower{}, upper{};  // per variable, the same on every element
};

// [blade.property_factors]: the built blade's section properties over the design's, per element
// (docs/input.md, docs/model.md §8): the manufacturing tolerances of a Monte Carlo. mass, EIy, EIz, GJ
// multiply the section the design gives (any section); b_s, h_s, t_b, t_h (box beam only) multiply the box
// dimensions of the design before the box-beam formulas. Each has one value per element (1 when not given);
// an empty vector (a case built in code) is all ones.
struct PropertyFactors {
  bool given = false;  // the case has the table
  std::vector<double> mass, EIy, EIz, GJ;
  std::vector<double> b_s, h_s, t_b, t_h;
};
inline constexpr std::pair<double, double> kPropertyFactorRange{0.5, 1.5};

struct BladeInput {
  int elements = 5;
  std::vector<double> element_edges;  // fractions of blade length, 0 .. 1, size elements + 1
  SectionKind section = SectionKind::generic;
  BladeProperties properties;
  std::optional<BoxBeamInput> boxbeam;  // present iff section == boxbeam
  PropertyFactors property_factors;
};

struct AeroInput {
  double lock_number = 5.5;
  double solidity = 0.07;
  double chord = 0.055;  // c/R
  double cl_alpha = 6.283185307179586;
  double cd0 = 0.01;
  double cm0 = 0.0;
  InflowModel inflow = InflowModel::uniform;
  ReverseFlowModel reverse_flow = ReverseFlowModel::linear;
  // Mean lift coefficient at which the trim warns of stall (the model has none; docs/input.md).
  double stall_lift_coefficient = 1.2;
};

// [flight]: the speed, as the hub-plane advance ratio μ (fixed; the propulsive trim then finds the shaft
// tilt α_s for it) or as the free-stream speed V/ΩR (`flight_speed`; then μ = V cos α_s and the
// free-stream inflow V sin α_s follow the trimmed tilt, docs/model.md §5). Exactly one is given.
struct FlightInput {
  double advance_ratio = 0.30;         // μ, hub plane (when flight_speed is not given)
  std::optional<double> flight_speed;  // V/ΩR, the free stream
};

// The ranges of the trim controls and tilts (degrees) and of the inflow ratio: both the input's
// initial guesses and the trim the analysis accepts (docs/model.md, "Trim limits").
inline constexpr std::pair<double, double> kCollectiveRangeDeg{-20.0, 40.0};
inline constexpr std::pair<double, double> kCyclicRangeDeg{-30.0, 30.0};
inline constexpr std::pair<double, double> kTiltRangeDeg{-30.0, 30.0};  // shaft and lateral
inline constexpr std::pair<double, double> kInflowRatioRange{-0.5, 0.5};

struct TrimInput {
  TrimType type = TrimType::propulsive;
  double CW_over_sigma = 0.07;  // propulsive
  double CT_over_sigma = 0.07;  // wind_tunnel
  double fuselage_drag = 0.01;  // f / (π R²)
  double cg_below_hub = 0.2;    // h / R
  double theta0_deg = 8.0;      // prescribed value, or initial guess
  double theta1c_deg = 0.0;
  double theta1s_deg = 0.0;
  double shaft_tilt_deg = 0.0;  // forward tilt positive
  double inflow_ratio = 0.04;   // prescribed: λ, positive down, relative to the hub plane
};

struct AnalysisInput {
  int modes = 12;  // response modes (3 each of lag, flap, torsion, axial; the paper used 8)
  int time_elements = 6;
  int time_order = 5;  // polynomial order in each time element (docs/model.md: why not 4)
  int stability_modes = 6;
  int floquet_steps = 64;           // Magnus steps for the transition matrix
  int floquet_samples = 24;         // azimuths where M, C, K are evaluated (interpolated between)
  double structural_damping = 0.0;  // viscous damping ratio added to every mode
  double tolerance = 1e-8;          // Newton convergence on the residual norms
  int max_iterations = 50;
  // A case whose estimated run time (input/plausibility.hpp) exceeds this is refused: the default keeps
  // the hundreds of analyses of an optimization practical; raise it for one large analysis.
  double max_run_seconds = 5.0;
  // "idealized" widens the bending, torsion and hinge ranges to 1e3; the output then says so in one
  // line (input::plausibility_notice).
  Plausibility plausibility = Plausibility::real;
  StabilityCoordinates stability_coordinates = StabilityCoordinates::blade;
};

// [optimization] (docs/input.md, docs/optimization.md): the paper's problem (docs/model.md §9), minimise J
// (Eq. 22) subject to the behaviour constraints that are given (each sub-table switches its kind on)
// and the side constraints of [design_variables]. Each entry keeps where it was given (`at`:
// "file:line: key"), so that a problem the analysis finds later (a root label the Floquet stage does
// not identify, a mode the basis lacks) is bad input naming its key.
struct StabilityConstraintInput {
  std::string label;    // Floquet root, e.g. "1L"; empty: every root of the stability analysis
  double margin = 0.0;  // ε_k of α_k + ε_k ≤ 0, per rev
  std::string at;
  std::vector<std::string> conditions;  // the flight conditions it applies at; empty: every one
  std::string conditions_at;            // where `conditions` was given
};
struct FrequencyWindowInput {
  std::string label;                // rotating mode, e.g. "1F"
  double lower = 0.0, upper = 0.0;  // per rev, ω_L ≤ ω ≤ ω_U (Eq. 3-4)
  std::string at;
};
enum class ConditionObjective { weighted, worst };
struct OptimizationInput {
  bool given = false;
  // Over several flight conditions: Σ w_i J_i / Σ w_i, or the largest J_i of a condition with w_i > 0
  // (min–max by a bound variable, docs/optimization.md).
  ConditionObjective objective = ConditionObjective::weighted;
  std::string optimizer = "slsqp";   // slsqp | ccsaq | ipopt
  std::string sensitivity = "auto";  // direct | adjoint | auto | fd
  int max_iterations = 30;
  double ftol_rel = 1e-3, ftol_abs = 1e-6;  // the paper's termination (docs/model.md §9)
  double feasibility_tolerance = 1e-5;      // on each scaled constraint (docs/optimization.md)
  std::vector<StabilityConstraintInput> stability;
  std::vector<FrequencyWindowInput> frequencies;
  std::optional<double> autorotation_minimum;  // I/I_b ≥ R_A (Eq. 6)
  std::string autorotation_at;
};

// [[flight_conditions]]: one flight condition of a multi-point case, [flight] and [trim] with the
// condition's own keys over them (docs/input.md).
struct FlightConditionInput {
  std::string name;     // unique, [A-Za-z0-9_-]
  double weight = 1.0;  // in the objective; 0: a condition that only constrains
  FlightInput flight;
  TrimInput trim;
  std::string at;  // "file:line: flight_conditions[i]"
};

struct CaseInput {
  std::string path;  // for messages
  RotorInput rotor;
  BladeInput blade;
  DesignInput design;
  DesignVariablesInput design_variables;
  std::optional<AeroInput> aero;      // required by `analyze`
  std::optional<FlightInput> flight;  // required by `analyze`
  std::optional<TrimInput> trim;      // required by `analyze`
  AnalysisInput analysis;
  OptimizationInput optimization;
  // Several flight conditions; empty: one, [flight] and [trim]. With conditions, `flight` and `trim`
  // hold the first condition's, and condition_case gives each one as a single-condition case.
  std::vector<FlightConditionInput> conditions;
  std::string condition;  // the name of the condition this case is (condition_case), or empty
};

// The number of flight conditions of `c` (1 without [[flight_conditions]]).
inline std::size_t condition_count(const CaseInput& c) {
  return c.conditions.empty() ? 1 : c.conditions.size();
}
// Condition i of `c` as a single-condition case: its [flight] and [trim], no `conditions`, `condition`
// its name. Without conditions (i = 0), `c` itself.
CaseInput condition_case(const CaseInput& c, std::size_t i);
// The index of the condition named `name`; InputError naming the known ones otherwise.
std::size_t condition_index(const CaseInput& c, const std::string& name);

// The selection in effect: c.design_variables with `elements` filled in (every element of the blade's
// current mesh unless design_variables.elements was given). Without a table (`given` false, also
// for a CaseInput built in code) every variable is free with the default bounds of the section kind.
DesignVariablesInput design_variables_of(const CaseInput& c);
// Its elements, counted from 1 at the root.
std::vector<int> free_elements(const CaseInput& c);

// Parse and validate a case file. Throws rotoropt::InputError with one line
// "<file>:<line>: <key>: <problem>" on any bad input.
CaseInput read_case(const std::string& path);
// Same, from a string (tests); `name` stands for the file name in messages.
CaseInput parse_case(const std::string& toml_text, const std::string& name);

}  // namespace rotoropt::input
