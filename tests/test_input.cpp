// Case input (src/rotoropt/input): valid cases parse to the right values; every kind of bad input
// throws InputError with one line naming the file, the dotted key and the problem.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/case_input.hpp"
#include "rotoropt/input/plausibility.hpp"
#include "rotoropt/input/remesh.hpp"

namespace {

using rotoropt::InputError;
using namespace rotoropt::input;

const std::string kFile = "cases/test.toml";

// A complete generic case using every table.
const std::string kGeneric = R"(# generic test case
[rotor]
blades = 4
hub_offset = 0.05
precone_deg = 2.5
root = "articulated"
flap_spring = 0.1
lag_spring = 0.2
lag_damper = 0.003

[blade]
elements = 4
section = "generic"

[blade.properties]
station = [0.0, 0.5, 1.0]
mass = 1
EIy = [0.0108, 0.0100, 0.0090]
EIz = 0.0268
GJ = 0.00615
EA = 1.0e4
km1 = 0.0132
km2 = 0.0247
kA = 0.029
twist_deg = [0.0, -4.0, -8.0]

[design]
m_ns = [0.0, 0.0, 0.01, 0.02]
y_ns = 0.05
EIy_scale = 1.2

[aero]
lock_number = 5.5
solidity = 0.07
chord = 0.055
inflow = "drees"

[flight]
advance_ratio = 0.3

[trim]
type = "propulsive"
CW_over_sigma = 0.08
theta0_deg = 10

[analysis]
modes = 10
tolerance = 1e-6
)";

// A complete box-beam case with explicit element edges.
const std::string kBoxbeam = R"([rotor]
blades = 3
root = "hingeless"

[blade]
element_edges = [0.0, 0.25, 0.6, 1.0]
section = "boxbeam"

[blade.properties]
km1 = 0.0
km2 = 0.0247

[blade.boxbeam]
b_s = [3.0, 2.8, 2.5]
h_s = 1.2
t_b = 0.3
t_h = [0.3, 0.25, 0.2]
E = 10.5e6
G = 2.6e6
weight_density = 0.1
rpm = 360
radius = 193.0

[design]
m_ns = 0.01
y0 = 0.0
EIy_scale = 1.0
)";

// `text` with the first `from` replaced by `to` (the test fails if `from` is absent).
std::string replace(std::string text, std::string_view from, std::string_view to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: \"" << from << "\" not in the case";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The 1-based line of `text` holding the first `fragment`.
int line_of(const std::string& text, std::string_view fragment) {
  const auto at = text.find(fragment);
  EXPECT_NE(at, std::string::npos) << "test bug: \"" << fragment << "\" not in the case";
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Checks that `parse` throws InputError whose message is one line starting with the file name and
// containing every fragment.
template <class F>
testing::AssertionResult throws_input_error(F&& parse, const std::string& file,
                                            std::initializer_list<std::string_view> fragments) {
  try {
    parse();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.find('\n') != std::string::npos) return testing::AssertionFailure() << "not one line: " << msg;
    if (msg.rfind(file + ":", 0) != 0)
      return testing::AssertionFailure() << "does not start with \"" << file << ":\": " << msg;
    for (auto f : fragments) {
      if (msg.find(f) == std::string::npos)
        return testing::AssertionFailure() << "message \"" << msg << "\" lacks \"" << f << "\"";
    }
    return testing::AssertionSuccess() << msg;
  } catch (const std::exception& e) {
    return testing::AssertionFailure() << "threw something other than InputError: " << e.what();
  }
  return testing::AssertionFailure() << "did not throw";
}

testing::AssertionResult rejects(const std::string& text, std::initializer_list<std::string_view> fragments) {
  return throws_input_error([&] { parse_case(text, kFile); }, kFile, fragments);
}

std::string at_line(int line) {
  return kFile + ":" + std::to_string(line) + ":";
}

// ---------------------------------------------------------------------------------------------
// Valid cases

TEST(CaseInput, GenericCaseParses) {
  const CaseInput c = parse_case(kGeneric, kFile);
  EXPECT_EQ(c.path, kFile);

  EXPECT_EQ(c.rotor.blades, 4);
  EXPECT_DOUBLE_EQ(c.rotor.hub_offset, 0.05);
  EXPECT_DOUBLE_EQ(c.rotor.precone_deg, 2.5);
  EXPECT_EQ(c.rotor.root, RootType::articulated);
  EXPECT_DOUBLE_EQ(c.rotor.flap_spring, 0.1);
  EXPECT_DOUBLE_EQ(c.rotor.lag_spring, 0.2);
  EXPECT_DOUBLE_EQ(c.rotor.lag_damper, 0.003);

  const BladeInput& b = c.blade;
  EXPECT_EQ(b.elements, 4);
  EXPECT_EQ(b.element_edges, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(b.section, SectionKind::generic);
  EXPECT_FALSE(b.boxbeam.has_value());

  const BladeProperties& p = b.properties;
  EXPECT_EQ(p.station, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(p.mass.values, (std::vector<double>{1.0}));  // integer accepted as a float
  EXPECT_EQ(p.EIy.values, (std::vector<double>{0.0108, 0.0100, 0.0090}));
  EXPECT_EQ(p.EIz.values, (std::vector<double>{0.0268}));
  EXPECT_EQ(p.GJ.values, (std::vector<double>{0.00615}));
  EXPECT_EQ(p.EA.values, (std::vector<double>{1.0e4}));
  EXPECT_EQ(p.km1.values, (std::vector<double>{0.0132}));
  EXPECT_EQ(p.km2.values, (std::vector<double>{0.0247}));
  EXPECT_EQ(p.kA.values, (std::vector<double>{0.029}));
  EXPECT_EQ(p.eg.values, (std::vector<double>{0.0}));  // defaults
  EXPECT_EQ(p.eA.values, (std::vector<double>{0.0}));
  EXPECT_EQ(p.twist_deg.values, (std::vector<double>{0.0, -4.0, -8.0}));

  // Per-element design values broadcast to `elements`; absent keys take their defaults.
  EXPECT_EQ(c.design.m_ns, (std::vector<double>{0.0, 0.0, 0.01, 0.02}));
  EXPECT_EQ(c.design.y_ns, (std::vector<double>(4, 0.05)));
  EXPECT_EQ(c.design.y0, (std::vector<double>(4, 0.0)));
  EXPECT_EQ(c.design.EIy_scale, (std::vector<double>(4, 1.2)));
  EXPECT_EQ(c.design.EIz_scale, (std::vector<double>(4, 1.0)));
  EXPECT_EQ(c.design.GJ_scale, (std::vector<double>(4, 1.0)));

  ASSERT_TRUE(c.aero.has_value());
  EXPECT_DOUBLE_EQ(c.aero->lock_number, 5.5);
  EXPECT_DOUBLE_EQ(c.aero->solidity, 0.07);
  EXPECT_DOUBLE_EQ(c.aero->chord, 0.055);
  EXPECT_DOUBLE_EQ(c.aero->cl_alpha, 2.0 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(c.aero->cd0, 0.01);
  EXPECT_DOUBLE_EQ(c.aero->cm0, 0.0);
  EXPECT_EQ(c.aero->inflow, InflowModel::drees);

  ASSERT_TRUE(c.flight.has_value());
  EXPECT_DOUBLE_EQ(c.flight->advance_ratio, 0.3);

  ASSERT_TRUE(c.trim.has_value());
  EXPECT_EQ(c.trim->type, TrimType::propulsive);
  EXPECT_DOUBLE_EQ(c.trim->CW_over_sigma, 0.08);
  EXPECT_DOUBLE_EQ(c.trim->fuselage_drag, 0.01);
  EXPECT_DOUBLE_EQ(c.trim->cg_below_hub, 0.2);
  EXPECT_DOUBLE_EQ(c.trim->theta0_deg, 10.0);
  EXPECT_DOUBLE_EQ(c.trim->theta1c_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.trim->theta1s_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.trim->shaft_tilt_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.trim->inflow_ratio, 0.04);

  EXPECT_EQ(c.analysis.modes, 10);
  EXPECT_EQ(c.analysis.time_elements, 6);
  EXPECT_EQ(c.analysis.time_order, 5);
  EXPECT_EQ(c.analysis.stability_modes, 6);
  EXPECT_DOUBLE_EQ(c.analysis.structural_damping, 0.0);
  EXPECT_DOUBLE_EQ(c.analysis.tolerance, 1e-6);
  EXPECT_EQ(c.analysis.max_iterations, 50);
}

TEST(CaseInput, BoxbeamCaseParses) {
  const CaseInput c = parse_case(kBoxbeam, kFile);
  EXPECT_EQ(c.rotor.blades, 3);
  EXPECT_EQ(c.rotor.root, RootType::hingeless);
  EXPECT_DOUBLE_EQ(c.rotor.hub_offset, 0.0);
  EXPECT_DOUBLE_EQ(c.rotor.precone_deg, 0.0);

  const BladeInput& b = c.blade;
  EXPECT_EQ(b.elements, 3);
  EXPECT_EQ(b.element_edges, (std::vector<double>{0.0, 0.25, 0.6, 1.0}));
  EXPECT_EQ(b.section, SectionKind::boxbeam);
  // Only the aerodynamic/inertial section keys are read; the rest come from the box.
  EXPECT_TRUE(b.properties.station.empty());
  EXPECT_TRUE(b.properties.mass.values.empty());
  EXPECT_TRUE(b.properties.EIy.values.empty());
  EXPECT_TRUE(b.properties.EA.values.empty());
  EXPECT_EQ(b.properties.km1.values, (std::vector<double>{0.0}));
  EXPECT_EQ(b.properties.km2.values, (std::vector<double>{0.0247}));
  EXPECT_TRUE(b.properties.kA.values.empty());  // follows from the box walls

  ASSERT_TRUE(b.boxbeam.has_value());
  const BoxBeamInput& bb = *b.boxbeam;
  EXPECT_EQ(bb.b_s, (std::vector<double>{3.0, 2.8, 2.5}));
  EXPECT_EQ(bb.h_s, (std::vector<double>(3, 1.2)));
  EXPECT_EQ(bb.t_b, (std::vector<double>(3, 0.3)));
  EXPECT_EQ(bb.t_h, (std::vector<double>{0.3, 0.25, 0.2}));
  EXPECT_DOUBLE_EQ(bb.youngs_modulus_psi, 10.5e6);
  EXPECT_DOUBLE_EQ(bb.shear_modulus_psi, 2.6e6);
  EXPECT_DOUBLE_EQ(bb.weight_density_lb_in3, 0.1);
  EXPECT_DOUBLE_EQ(bb.rotor_speed_rpm, 360.0);
  EXPECT_DOUBLE_EQ(bb.radius_in, 193.0);

  EXPECT_EQ(c.design.m_ns, (std::vector<double>(3, 0.01)));
  EXPECT_EQ(c.design.y0, (std::vector<double>(3, 0.0)));
  EXPECT_EQ(c.design.EIy_scale, (std::vector<double>(3, 1.0)));

  EXPECT_FALSE(c.aero.has_value());
  EXPECT_FALSE(c.flight.has_value());
  EXPECT_FALSE(c.trim.has_value());
  EXPECT_EQ(c.analysis.modes, 12);
}

TEST(CaseInput, MinimalCaseTakesDefaults) {
  const std::string text = R"([rotor]
blades = 2
root = "hingeless"
[blade]
elements = 2
[blade.properties]
mass = 1.0
EIy = 0.01
EIz = 0.02
GJ = 0.003
EA = 1e4
km1 = 0.01
km2 = 0.02
)";
  const CaseInput c = parse_case(text, kFile);
  EXPECT_EQ(c.blade.section, SectionKind::generic);
  EXPECT_EQ(c.blade.element_edges, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_TRUE(c.blade.properties.station.empty());
  EXPECT_EQ(c.blade.properties.twist_deg.values, (std::vector<double>{0.0}));
  EXPECT_EQ(c.design.m_ns, (std::vector<double>(2, 0.0)));
  EXPECT_EQ(c.design.GJ_scale, (std::vector<double>(2, 1.0)));
  EXPECT_EQ(c.analysis.time_order, 5);
  EXPECT_DOUBLE_EQ(c.analysis.tolerance, 1e-8);
}

TEST(CaseInput, ElementsAndEdgesMayBothBeGivenIfTheyAgree) {
  const std::string edges = "element_edges = [0.0, 0.4, 0.7, 0.9, 1.0]";
  const CaseInput c = parse_case(replace(kGeneric, "elements = 4", "elements = 4\n" + edges), kFile);
  EXPECT_EQ(c.blade.elements, 4);
  EXPECT_EQ(c.blade.element_edges, (std::vector<double>{0.0, 0.4, 0.7, 0.9, 1.0}));

  EXPECT_TRUE(
      rejects(replace(kGeneric, "elements = 4", "elements = 3\n" + edges), {"blade.elements", "disagrees"}));
}

TEST(CaseInput, OtherTrimTypes) {
  const std::string wind = replace(kGeneric, "type = \"propulsive\"\nCW_over_sigma = 0.08",
                                   "type = \"wind_tunnel\"\nCT_over_sigma = 0.09\nshaft_tilt_deg = -3");
  const CaseInput c = parse_case(wind, kFile);
  EXPECT_EQ(c.trim->type, TrimType::wind_tunnel);
  EXPECT_DOUBLE_EQ(c.trim->CT_over_sigma, 0.09);
  EXPECT_DOUBLE_EQ(c.trim->shaft_tilt_deg, -3.0);

  const std::string prescribed =
      replace(kGeneric, "type = \"propulsive\"", "type = \"prescribed\"\ninflow_ratio = 0.05");
  const CaseInput p = parse_case(prescribed, kFile);
  EXPECT_EQ(p.trim->type, TrimType::prescribed);
  EXPECT_DOUBLE_EQ(p.trim->inflow_ratio, 0.05);
  EXPECT_DOUBLE_EQ(p.trim->CW_over_sigma, 0.08);  // accepted as an initial guess
}

TEST(CaseInput, ReadCaseReadsAFile) {
  const std::filesystem::path path = std::filesystem::path(testing::TempDir()) / "rotoropt_test_input.toml";
  {
    std::ofstream out(path);
    out << kBoxbeam;
  }
  const CaseInput c = read_case(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(c.path, path.string());
  EXPECT_EQ(c.blade.elements, 3);
}

// ---------------------------------------------------------------------------------------------
// Bad input: one test per kind

TEST(CaseInputErrors, MissingRequiredKey) {
  const std::string text = replace(kGeneric, "blades = 4\n", "");
  // Reported at the line of the enclosing table.
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "[rotor]")), "rotor.blades", "missing required key"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "km2 = 0.0247\n", ""), {"blade.properties.km2", "missing"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "solidity = 0.07\n", ""), {"aero.solidity", "missing"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "elements = 4\n", ""), {"blade.elements", "missing"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "CW_over_sigma = 0.08\n", ""), {"trim.CW_over_sigma", "missing"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "rpm = 360\n", ""), {"blade.boxbeam.rpm", "missing"}));
}

TEST(CaseInputErrors, MissingRequiredTable) {
  const std::string no_rotor = replace(kGeneric,
                                       "[rotor]\nblades = 4\nhub_offset = 0.05\nprecone_deg = 2.5\n"
                                       "root = \"articulated\"\nflap_spring = 0.1\nlag_spring = 0.2\n"
                                       "lag_damper = 0.003\n",
                                       "");
  EXPECT_TRUE(rejects(no_rotor, {"rotor", "missing required table"}));
  const std::string no_box = kBoxbeam.substr(0, kBoxbeam.find("[blade.boxbeam]"));
  EXPECT_TRUE(rejects(no_box, {"blade.boxbeam", "missing required table"}));
}

TEST(CaseInputErrors, UnknownKey) {
  const std::string text = replace(kGeneric, "EIy = [", "EIyy = [");
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "EIyy")), "blade.properties.EIyy", "unknown key"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "modes = 10", "mode = 10"), {"analysis.mode", "unknown key"}));
}

TEST(CaseInputErrors, UnknownTable) {
  EXPECT_TRUE(rejects(kGeneric + "[fuselage]\ndrag = 1.0\n", {"fuselage", "unknown table"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "[design]", "[blade.extra]\nx = 1\n[design]"),
                      {"blade.extra", "unknown table"}));
}

TEST(CaseInputErrors, WrongType) {
  EXPECT_TRUE(rejects(replace(kGeneric, "blades = 4", "blades = \"four\""),
                      {"rotor.blades", "expected an integer", "string"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "blades = 4", "blades = 4.0"),
                      {"rotor.blades", "expected an integer", "float"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "EIz = 0.0268", "EIz = \"stiff\""),
                      {"blade.properties.EIz", "expected a number"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "twist_deg = [0.0, -4.0, -8.0]", "twist_deg = [\"a\", \"b\", \"c\"]"),
                      {"blade.properties.twist_deg[0]", "expected a number", "string"}));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "root = \"articulated\"", "root = 1"), {"rotor.root", "expected a string"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "root = \"articulated\"", "root = \"gimballed\""),
                      {"rotor.root", "must be one of", "gimballed"}));
  const std::string flight_number =
      replace(replace(kGeneric, "[flight]\nadvance_ratio = 0.3\n", ""), "[rotor]", "flight = 0.3\n[rotor]");
  EXPECT_TRUE(rejects(flight_number, {"flight", "expected a table", "float"}));
}

TEST(CaseInputErrors, ArrayLengthDisagreesWithStation) {
  EXPECT_TRUE(rejects(replace(kGeneric, "EIy = [0.0108, 0.0100, 0.0090]", "EIy = [0.0108, 0.0100]"),
                      {"blade.properties.EIy", "expected 3 values", "got 2"}));
}

TEST(CaseInputErrors, StationRequiredForArrays) {
  EXPECT_TRUE(rejects(replace(kGeneric, "station = [0.0, 0.5, 1.0]\n", ""),
                      {"blade.properties.station", "missing required key"}));
}

TEST(CaseInputErrors, NegativeStiffness) {
  const std::string text = replace(kGeneric, "EIz = 0.0268", "EIz = -0.01");
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "EIz = -0.01")), "blade.properties.EIz",
                             "must be in [1e-05, 1] (got -0.01)"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "EIy = [0.0108, 0.0100, 0.0090]", "EIy = [0.0108, -0.0100, 0.0090]"),
                      {"blade.properties.EIy[1]", "must be in [1e-05, 1]"}));
}

TEST(CaseInputErrors, ZeroMass) {
  EXPECT_TRUE(rejects(replace(kGeneric, "mass = 1", "mass = 0"),
                      {"blade.properties.mass", "must be in [0.01, 100] (got 0)"}));
}

TEST(CaseInputErrors, StationsOutOfOrder) {
  EXPECT_TRUE(rejects(replace(kGeneric, "station = [0.0, 0.5, 1.0]", "station = [0.0, 1.0, 0.5]"),
                      {"blade.properties.station[2]", "increasing"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "station = [0.0, 0.5, 1.0]", "station = [0.1, 0.5, 1.0]"),
                      {"blade.properties.station[0]", "must be 0"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "station = [0.0, 0.5, 1.0]", "station = [0.0, 0.5, 0.9]"),
                      {"blade.properties.station[2]", "must be 1"}));
}

TEST(CaseInputErrors, ElementEdgesNotIncreasing) {
  EXPECT_TRUE(rejects(replace(kBoxbeam, "[0.0, 0.25, 0.6, 1.0]", "[0.0, 0.6, 0.6, 1.0]"),
                      {"blade.element_edges[2]", "strictly increasing"}));
}

TEST(CaseInputErrors, UnreadableFile) {
  const std::string missing = "/nonexistent/dir/case.toml";
  EXPECT_TRUE(throws_input_error([&] { read_case(missing); }, missing, {"cannot read file"}));
  const std::string dir = testing::TempDir();
  EXPECT_TRUE(throws_input_error([&] { read_case(dir); }, dir, {"cannot read file"}));
}

TEST(CaseInputErrors, TomlSyntaxError) {
  const std::string text = replace(kGeneric, "chord = 0.055", "chord = = 0.055");
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "chord = ="))}));
  EXPECT_TRUE(rejects(replace(kGeneric, "modes = 10", "modes = 10\nmodes = 12"),
                      {at_line(line_of(kGeneric, "modes") + 1)}));
}

TEST(CaseInputErrors, BoxbeamKeyWithGenericSection) {
  const std::string text = replace(kBoxbeam, "section = \"boxbeam\"", "section = \"generic\"");
  EXPECT_TRUE(rejects(text, {"blade.boxbeam", "only allowed with section = \"boxbeam\""}));
  // ... and the other way round: generic-only keys with a box beam.
  EXPECT_TRUE(rejects(replace(kBoxbeam, "km1 = 0.0", "km1 = 0.0\nEIy = 0.01"),
                      {"blade.properties.EIy", "not allowed with section = \"boxbeam\""}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "km1 = 0.0", "km1 = 0.0\nkA = 0.02"),
                      {"blade.properties.kA", "not allowed"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "y0 = 0.0", "y0 = 0.1"), {"design.y0", "only allowed with section"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "EIy_scale = 1.0", "EIy_scale = [1.0, 1.0, 1.1]"),
                      {"design.EIy_scale[2]", "only allowed with section"}));
}

TEST(CaseInputErrors, PerElementArrayOfWrongLength) {
  EXPECT_TRUE(rejects(replace(kGeneric, "m_ns = [0.0, 0.0, 0.01, 0.02]", "m_ns = [0.0, 0.01]"),
                      {"design.m_ns", "expected 4 values", "got 2"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "b_s = [3.0, 2.8, 2.5]", "b_s = [3.0, 2.8]"),
                      {"blade.boxbeam.b_s", "expected 3 values", "got 2"}));
}

TEST(CaseInputErrors, NanValue) {
  EXPECT_TRUE(rejects(replace(kGeneric, "GJ = 0.00615", "GJ = nan"), {"blade.properties.GJ", "finite"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "y_ns = 0.05", "y_ns = -inf"), {"design.y_ns", "finite"}));
}

TEST(CaseInputErrors, OtherRangeAndConsistencyChecks) {
  EXPECT_TRUE(rejects(replace(kGeneric, "hub_offset = 0.05", "hub_offset = 1.0"),
                      {"rotor.hub_offset", "must be in [0, 0.25] (got 1)"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "precone_deg = 2.5", "precone_deg = -30"), {"rotor.precone_deg"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "root = \"hingeless\"", "root = \"hingeless\"\nlag_damper = 0.1"),
                      {"rotor.lag_damper", "articulated"}));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "elements = 4", "elements = 51"), {"blade.elements", "between 1 and 50"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "t_b = 0.3", "t_b = 0.6"), {"blade.boxbeam.t_b", "2*t_b < h_s"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "t_h = [0.3, 0.25, 0.2]", "t_h = [0.3, 0.25, 1.3]"),
                      {"blade.boxbeam.t_h[2]", "2*t_h < b_s"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "CW_over_sigma = 0.08", "CW_over_sigma = 0.08\nCT_over_sigma = 0.08"),
                      {"trim.CT_over_sigma", "not allowed with type = \"propulsive\""}));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "advance_ratio = 0.3", "advance_ratio = 1.2"), {"flight.advance_ratio"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "modes = 10", "modes = 41"), {"analysis.modes", "between 1 and 40"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "inflow = \"drees\"", "inflow = \"momentum\""), {"aero.inflow"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "inflow = \"drees\"", "inflow = \"drees\"\nreverse_flow = \"abs\""),
                      {"aero.reverse_flow"}));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "modes = 10", "modes = 10\nfloquet_steps = 2"), {"analysis.floquet_steps"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "modes = 10", "modes = 10\nfloquet_steps = 8.5"),
                      {"analysis.floquet_steps"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "modes = 10", "modes = 10\nfloquet_samples = 4"),
                      {"analysis.floquet_samples", "8"}));
}

// Plausibility (docs/input.md): values that are valid numbers but no rotor has.
TEST(CasePlausibility, EveryReviewReproIsRefusedWithItsKeyAndRange) {
  struct Repro {
    std::string_view from, to, key, range;
  };
  const Repro repros[] = {
      {"mass = 1", "mass = 1e300", "blade.properties.mass", "[0.01, 100]"},
      {"EIy = [0.0108, 0.0100, 0.0090]", "EIy = 1e300", "blade.properties.EIy", "[1e-05, 1]"},
      {"km2 = 0.0247", "km2 = 1e300", "blade.properties.km2", "(0, 0.25]"},
      {"blades = 4", "blades = 4000000", "rotor.blades", "between 2 and 12"},
      {"blades = 4", "blades = 2147483647", "rotor.blades", "between 2 and 12"},
      {"blades = 4", "blades = 1", "rotor.blades", "between 2 and 12"},
      {"CW_over_sigma = 0.08", "CW_over_sigma = 1.0", "trim.CW_over_sigma", "(0, 0.2]"},
      {"advance_ratio = 0.3", "advance_ratio = 0.999", "flight.advance_ratio", "[0, 0.5]"},
      {"tolerance = 1e-6", "tolerance = 1e300", "analysis.tolerance", "[1e-13, 0.001]"},
      {"tolerance = 1e-6", "tolerance = 1e-300", "analysis.tolerance", "[1e-13, 0.001]"},
      {"modes = 10", "modes = 10\nmax_iterations = 2147483647", "analysis.max_iterations",
       "between 1 and 200"},
      {"theta0_deg = 10", "theta0_deg = 10\ntheta1c_deg = 1e6", "trim.theta1c_deg", "[-30, 30]"},
  };
  for (const Repro& r : repros) {
    const std::string text = replace(kGeneric, r.from, r.to);
    EXPECT_TRUE(rejects(text, {r.key, r.range})) << r.to;
  }
}

TEST(CasePlausibility, OffsetsLieOnTheChordAndWithinTheRadiusOfGyration) {
  // eg in R; the chord is 0.055 R and the elastic axis is at the quarter chord: eg in [-0.04125, 0.01375].
  EXPECT_TRUE(
      rejects(replace(kGeneric, "kA = 0.029", "kA = 0.029\neg = 0.5"), {"blade.properties.eg", "0.5"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "kA = 0.029", "kA = 0.029\neg = 0.02"),
                      {"blade.properties.eg", "on the chord", "0.01375"}));
  // eg = -0.03 lies on the chord but beyond km2 = 0.0247: no mass distribution has that.
  EXPECT_TRUE(rejects(replace(kGeneric, "kA = 0.029", "kA = 0.029\neg = -0.03"),
                      {"blade.properties.eg", "km2 = 0.0247"}));
  EXPECT_NO_THROW(parse_case(replace(kGeneric, "kA = 0.029", "kA = 0.029\neg = -0.02"), kFile));
  // y0 adds to eg, in chords: -0.5 c = -0.0275 R > km2.
  EXPECT_TRUE(rejects(replace(kGeneric, "y_ns = 0.05", "y_ns = 0.05\ny0 = -0.5"), {"design.y0", "km2"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "y_ns = 0.05", "y_ns = 0.3"), {"design.y_ns", "[-0.75, 0.25]"}));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "kA = 0.029", "kA = 0.029\neA = 0.014"), {"blade.properties.eA", "chord"}));
  // Radii of gyration cannot exceed the chord.
  EXPECT_TRUE(rejects(replace(kGeneric, "km1 = 0.0132", "km1 = 0.06"), {"blade.properties.km1", "chord"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "kA = 0.029", "kA = 0.07"), {"blade.properties.kA", "chord"}));
  // Nor can the polar radius of gyration be a vanishing part of it.
  EXPECT_TRUE(rejects(replace(replace(kGeneric, "km1 = 0.0132", "km1 = 0"), "km2 = 0.0247", "km2 = 1e-300"),
                      {"blade.properties.km2", "5% of the chord"}));
}

TEST(CasePlausibility, DesignScalesKeepTheElementStiffnessInRange) {
  // EIz = 0.0268 x 20 = 0.536 is within [1e-5, 1]; x 40 is out of the scale's own range; 0.0268 x 19 on
  // a stiffer baseline: 0.06 x 19 = 1.14 is out.
  EXPECT_NO_THROW(parse_case(replace(kGeneric, "EIy_scale = 1.2", "EIy_scale = 1.2\nEIz_scale = 20"), kFile));
  EXPECT_TRUE(rejects(replace(kGeneric, "EIy_scale = 1.2", "EIy_scale = 1.2\nEIz_scale = 40"),
                      {"design.EIz_scale", "[0.05, 20]"}));
  EXPECT_TRUE(rejects(replace(replace(kGeneric, "EIz = 0.0268", "EIz = 0.06"), "EIy_scale = 1.2",
                              "EIy_scale = 1.2\nEIz_scale = [1, 1, 19, 1]"),
                      {"design.EIz_scale[2]", "element 2", "lag stiffness"}));
}

TEST(CasePlausibility, BoxBeamResultsAndDimensionsAreChecked) {
  // At 10 rpm the same box is 1296 times stiffer relative to its centrifugal stiffening.
  EXPECT_TRUE(rejects(replace(kBoxbeam, "rpm = 360", "rpm = 10"), {"blade.boxbeam", "flap stiffness"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "G = 2.6e6", "G = 20e6"), {"blade.boxbeam.G", "must not exceed E"}));
  // Without [aero] the chord is 0.055 R = 10.6 in: a 12 in spar does not fit.
  EXPECT_TRUE(rejects(replace(kBoxbeam, "b_s = [3.0, 2.8, 2.5]", "b_s = [3.0, 12.0, 2.5]"),
                      {"blade.boxbeam.b_s[1]", "chord"}));
  EXPECT_TRUE(rejects(replace(kBoxbeam, "h_s = 1.2", "h_s = 3.0"), {"blade.boxbeam.h_s", "thickness"}));
}

TEST(CasePlausibility, ArticulatedRootMustCarryTorque) {
  const std::string base =
      replace(replace(kGeneric, "hub_offset = 0.05", "hub_offset = 0"), "lag_spring = 0.2", "lag_spring = 0");
  EXPECT_TRUE(rejects(base, {"rotor.hub_offset", "articulated", "cannot carry torque"}));
  EXPECT_NO_THROW(parse_case(replace(base, "lag_spring = 0", "lag_spring = 0.01"), kFile));
  EXPECT_NO_THROW(parse_case(replace(base, "hub_offset = 0", "hub_offset = 0.01"), kFile));
}

TEST(CasePlausibility, SolidityAndLockNumberMatchTheBlade) {
  // σ = N c / π = 4 x 0.055 / π = 0.0700.
  EXPECT_TRUE(rejects(replace(kGeneric, "solidity = 0.07", "solidity = 0.2"), {"aero.solidity", "0.070028"}));
  // A blade ten times heavier than the m0 of the Lock number has γ_eff = 5.5 / 10.
  EXPECT_TRUE(
      rejects(replace(kGeneric, "mass = 1", "mass = 10"), {"aero.lock_number", "effective Lock number"}));
}

TEST(CasePlausibility, ProblemsTooLargeAreRefusedNamingTheSizeKeys) {
  // 40 modes x 20 time elements x 8 = 6400 response unknowns: a dense Newton system of 330 MB that took
  // 19 s to solve when measured.
  EXPECT_TRUE(
      rejects(replace(kGeneric, "modes = 10", "modes = 40\ntime_elements = 20\ntime_order = 8"),
              {"analysis.modes", "analysis.time_elements = 20", "6407 response unknowns", "run time"}));
  // 1024 Floquet samples over 50 elements, within a 3 s allowance (an estimated 4 s; a Jet pass of the
  // section loads per spanwise point and sample).
  EXPECT_TRUE(rejects(replace(replace(replace(kGeneric, "modes = 10",
                                              "modes = 10\nfloquet_samples = 1024\nmax_run_seconds = 3"),
                                      "elements = 4", "elements = 50"),
                              "m_ns = [0.0, 0.0, 0.01, 0.02]", "m_ns = 0.01"),
                      {"analysis.floquet_samples", "blade.elements = 50", "run time"}));
  // The same case with the run-time allowance raised by the user is admitted; a tiny allowance refuses
  // even the default case.
  EXPECT_NO_THROW(
      parse_case(replace(replace(replace(kGeneric, "modes = 10",
                                         "modes = 10\nfloquet_samples = 1024\nmax_run_seconds = 600"),
                                 "elements = 4", "elements = 50"),
                         "m_ns = [0.0, 0.0, 0.01, 0.02]", "m_ns = 0.01"),
                 kFile));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "modes = 10", "modes = 10\nmax_run_seconds = 0.1\ntime_elements = 60"),
              {"analysis.max_run_seconds", "run time"}));
  // Each size key at its own maximum, the others at their defaults, is admitted: it runs quickly.
  EXPECT_NO_THROW(parse_case(replace(replace(kGeneric, "elements = 4", "elements = 50"),
                                     "m_ns = [0.0, 0.0, 0.01, 0.02]", "m_ns = 0.01"),
                             kFile));
  EXPECT_NO_THROW(parse_case(replace(kGeneric, "modes = 10", "modes = 40\nstability_modes = 40"), kFile));
  EXPECT_NO_THROW(parse_case(replace(kGeneric, "modes = 10", "modes = 10\nfloquet_steps = 1024"), kFile));
  EXPECT_NO_THROW(parse_case(replace(kGeneric, "modes = 10", "modes = 10\nfloquet_samples = 1024"), kFile));
  // The memory estimate against a given budget: the default case needs a few MB.
  const CaseInput c = parse_case(kGeneric, kFile);
  const ProblemSize z = estimate_size(c);
  EXPECT_DOUBLE_EQ(z.response_unknowns, 10.0 * 6 * 5 + 7);
  EXPECT_GT(z.memory_bytes, 8.0 * z.response_unknowns * z.response_unknowns);
  EXPECT_FALSE(find_implausible(c, 1e9).has_value());
  const auto p = find_implausible(c, 1e5);
  ASSERT_TRUE(p.has_value());
  EXPECT_NE(p->problem.find("GB"), std::string::npos) << p->problem;
  EXPECT_NE(p->problem.find("analysis.time_elements"), std::string::npos) << p->problem;
  EXPECT_GT(memory_budget_bytes(), 1e8);
  EXPECT_LE(memory_budget_bytes(), 16.0 * 1024 * 1024 * 1024);
}

TEST(CasePlausibility, RemeshChecksTheSizeAgain) {
  const CaseInput c = parse_case(replace(kGeneric, "m_ns = [0.0, 0.0, 0.01, 0.02]", "m_ns = 0.01"), kFile);
  EXPECT_TRUE(throws_input_error([&] { with_elements(c, 51); }, kFile, {"--elements", "between 1 and 50"}));
  EXPECT_TRUE(throws_input_error([&] { with_elements(c, 0); }, kFile, {"--elements", "between 1 and 50"}));
  EXPECT_EQ(with_elements(c, 50).blade.elements, 50);
}

// ---------------------------------------------------------------------------------------------
// [design_variables] (docs/input.md): defaults from docs/model.md §8, overrides, and every bad selection.

// kGeneric with a [design_variables] table `table` before [aero].
std::string with_dv(const std::string& base, const std::string& table) {
  if (base.find("[aero]") == std::string::npos) return base + "\n" + table;
  return replace(base, "[aero]", table + "\n[aero]");
}

TEST(CaseDesignVariables, DefaultsAreAllSixOnEveryElementWithTheBoundsOfModelMd) {
  const CaseInput g = parse_case(kGeneric, kFile);
  const DesignVariablesInput& dv = g.design_variables;
  EXPECT_FALSE(dv.given);
  EXPECT_EQ(dv.variables, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_FALSE(dv.elements_given);
  EXPECT_EQ(free_elements(g), (std::vector<int>{1, 2, 3, 4}));  // kGeneric has 4 elements
  // docs/model.md §8: m_ns in [0, 0.25], y_ns in [-0.2, 0.2], y0 in [-0.1, 0.1], scales in [0.5, 1.5].
  const std::array<double, 6> lo{0.0, -0.20, -0.10, 0.5, 0.5, 0.5}, hi{0.25, 0.20, 0.10, 1.5, 1.5, 1.5};
  EXPECT_EQ(dv.lower, lo);
  EXPECT_EQ(dv.upper, hi);

  const CaseInput b = parse_case(kBoxbeam, kFile);
  EXPECT_EQ(free_elements(b), (std::vector<int>{1, 2, 3}));
  // Box beam: b_s in [2.5, 3.5], h_s in [1.0, 1.27], t_b, t_h in [0.2, 0.5] in, except t_b's upper
  // bound of 0.49 in that keeps 2 t_b < h_s (docs/input.md).
  const std::array<double, 6> blo{0.0, -0.20, 2.50, 1.00, 0.20, 0.20},
      bhi{0.25, 0.20, 3.50, 1.27, 0.49, 0.50};
  EXPECT_EQ(b.design_variables.lower, blo);
  EXPECT_EQ(b.design_variables.upper, bhi);
  EXPECT_STREQ(design_variable_names(SectionKind::boxbeam)[2], "b_s");
  EXPECT_STREQ(design_variable_names(SectionKind::generic)[3], "EIy_scale");
}

TEST(CaseDesignVariables, SelectionAndBoundsAreRead) {
  const CaseInput c = parse_case(with_dv(kGeneric, R"([design_variables]
names = ["GJ_scale", "m_ns"]
elements = [4, 2]
[design_variables.bounds]
m_ns = [0.0, 0.1]
GJ_scale = [0.8, 1.2]
)"),
                                 kFile);
  const DesignVariablesInput& dv = c.design_variables;
  EXPECT_TRUE(dv.given);
  EXPECT_TRUE(dv.elements_given);
  EXPECT_EQ(dv.mesh_elements, 4);
  EXPECT_EQ(dv.variables, (std::vector<int>{0, 5}));  // in the order of D, whatever the order given
  EXPECT_EQ(dv.elements, (std::vector<int>{2, 4}));
  EXPECT_EQ(free_elements(c), (std::vector<int>{2, 4}));
  EXPECT_EQ(dv.lower[0], 0.0);
  EXPECT_EQ(dv.upper[0], 0.1);
  EXPECT_EQ(dv.lower[5], 0.8);
  EXPECT_EQ(dv.upper[5], 1.2);
  EXPECT_EQ(dv.lower[1], -0.20);  // not overridden: the default
  // A bound may be given for a variable that is not free (it is then unused).
  EXPECT_NO_THROW(parse_case(with_dv(kGeneric,
                                     "[design_variables]\nnames = [\"m_ns\"]\n"
                                     "[design_variables.bounds]\ny0 = [-0.05, 0.05]\n"),
                             kFile));
}

TEST(CaseDesignVariablesErrors, UnknownOrWrongKindVariable) {
  std::string text = with_dv(kGeneric, "[design_variables]\nnames = [\"m_ns\", \"EIy\"]\n");
  EXPECT_TRUE(
      rejects(text, {at_line(line_of(text, "names =")), "design_variables.names[1]",
                     "\"EIy\" is not a design variable", "m_ns, y_ns, y0, EIy_scale, EIz_scale, GJ_scale"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nnames = [\"b_s\"]\n"),
                      {"design_variables.names[0]", "\"b_s\" is only for section = \"boxbeam\""}));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables]\nnames = [\"m_ns\", \"y0\"]\n"),
                      {"design_variables.names[1]", "\"y0\" is only for section = \"generic\""}));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables]\nnames = [\"EIy_scale\"]\n"),
                      {"design_variables.names[0]", "only for section = \"generic\""}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nnames = [1]\n"),
                      {"design_variables.names[0]", "expected a string"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nnames = \"m_ns\"\n"),
                      {"design_variables.names", "expected an array"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nnames = []\n"),
                      {"design_variables.names", "at least one"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nname = [\"m_ns\"]\n"),
                      {"design_variables.name", "unknown key"}));
}

TEST(CaseDesignVariablesErrors, DuplicateNameOrElement) {
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nnames = [\"m_ns\", \"y_ns\", \"m_ns\"]\n"),
                      {"design_variables.names[2]", "\"m_ns\" is named twice", "names[0]"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nelements = [1, 3, 3]\n"),
                      {"design_variables.elements[2]", "element 3 is listed twice", "elements[1]"}));
}

TEST(CaseDesignVariablesErrors, ElementOutOfRange) {
  // kGeneric has 4 elements, counted from 1.
  const std::string text = with_dv(kGeneric, "[design_variables]\nelements = [1, 5]\n");
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "elements = [1, 5]")), "design_variables.elements[1]",
                             "element 5 does not exist", "4 elements"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nelements = [0]\n"),
                      {"design_variables.elements[0]", "element 0 does not exist"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nelements = [-1]\n"),
                      {"design_variables.elements[0]", "does not exist"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nelements = [9223372036854775807]\n"),
                      {"design_variables.elements[0]", "does not exist"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nelements = [1.0]\n"),
                      {"design_variables.elements[0]", "expected an integer"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables]\nelements = []\n"),
                      {"design_variables.elements", "at least one"}));
  EXPECT_NO_THROW(parse_case(with_dv(kGeneric, "[design_variables]\nelements = [4]\n"), kFile));
}

TEST(CaseDesignVariablesErrors, BadBounds) {
  std::string text = with_dv(kGeneric, "[design_variables.bounds]\nGJ_scale = [1.5, 0.5]\n");
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "GJ_scale = [1.5")), "design_variables.bounds.GJ_scale",
                             "lower bound 1.5 must be below the upper bound 0.5"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nm_ns = [0.1, 0.1]\n"),
                      {"design_variables.bounds.m_ns", "must be below"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nm_ns = [0.1]\n"),
                      {"design_variables.bounds.m_ns", "expected [lower, upper]"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nm_ns = 0.1\n"),
                      {"design_variables.bounds.m_ns", "expected an array of numbers"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nm_ns = [nan, 0.1]\n"),
                      {"design_variables.bounds.m_ns[0]", "finite"}));
  // A bound for a variable of the other section kind, or of none.
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nt_b = [0.2, 0.4]\n"),
                      {"design_variables.bounds.t_b", "only for section = \"boxbeam\""}));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables.bounds]\nGJ_scale = [0.5, 1.5]\n"),
                      {"design_variables.bounds.GJ_scale", "only for section = \"generic\""}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nmass = [0.5, 1.5]\n"),
                      {"design_variables.bounds.mass", "\"mass\" is not a design variable"}));
}

TEST(CaseDesignVariablesErrors, BoundsOutsideTheSchemaRanges) {
  // The bounds obey the ranges of the initial values: scales in [0.05, 20], m_ns in [0, 5], y_ns
  // and y0 on the chord [-0.75, 0.25], box sides [0.1, 100] in, walls [0.001, 10] in.
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nEIy_scale = [0.01, 1.5]\n"),
                      {"design_variables.bounds.EIy_scale[0]", "must be in [0.05, 20]"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nm_ns = [-0.1, 0.25]\n"),
                      {"design_variables.bounds.m_ns[0]", "must be in [0, 5]"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\ny_ns = [-0.2, 0.3]\n"),
                      {"design_variables.bounds.y_ns[1]", "must be in [-0.75, 0.25]"}));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables.bounds]\nt_h = [0.0, 0.3]\n"),
                      {"design_variables.bounds.t_h[0]", "must be in [0.001, 10]"}));
}

TEST(CaseDesignVariablesErrors, InitialValueOutsideItsBounds) {
  // kGeneric's m_ns = [0.0, 0.0, 0.01, 0.02]: element 1 (index 0) is below 0.005.
  std::string text = with_dv(kGeneric, "[design_variables.bounds]\nm_ns = [0.005, 0.25]\n");
  EXPECT_TRUE(
      rejects(text, {at_line(line_of(text, "m_ns = [0.0, 0.0")), "design.m_ns[0]",
                     "initial value 0 of free variable m_ns[1] is outside its bounds [0.005, 0.25]"}));
  // Elements 1 and 2 fixed: the free ones (3, 4) are inside.
  EXPECT_NO_THROW(parse_case(with_dv(kGeneric,
                                     "[design_variables]\nelements = [3, 4]\n"
                                     "[design_variables.bounds]\nm_ns = [0.005, 0.25]\n"),
                             kFile));
  // Not free: its bounds do not bind the initial value.
  EXPECT_NO_THROW(parse_case(with_dv(kGeneric,
                                     "[design_variables]\nnames = [\"y_ns\"]\n"
                                     "[design_variables.bounds]\nm_ns = [0.005, 0.25]\n"),
                             kFile));
  // A uniform value is named without an index; the default initial scale 1 is outside [1.1, 1.5].
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nEIy_scale = [0.5, 1.1]\n"),
                      {"design.EIy_scale:", "initial value 1.2", "[0.5, 1.1]"}));
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\nEIz_scale = [1.1, 1.5]\n"),
                      {"design.EIz_scale:", "initial value 1 ", "EIz_scale[1]"}));
  // Box beam: kBoxbeam's b_s = [3.0, 2.8, 2.5] in.
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables.bounds]\nb_s = [2.6, 3.5]\n"),
                      {"blade.boxbeam.b_s[2]", "initial value 2.5 of free variable b_s[3]"}));
}

TEST(CaseDesignVariablesErrors, WallBoundsThatLeaveNoHollow) {
  // Both free: the thickest wall against the smallest side, 2 * 0.6 = 1.2 >= h_s lower bound 1.0.
  std::string text = with_dv(kBoxbeam, "[design_variables.bounds]\nt_b = [0.2, 0.6]\n");
  EXPECT_TRUE(rejects(text, {at_line(line_of(text, "t_b = [0.2")), "design_variables.bounds.t_b",
                             "no hollow on element 1", "2*t_b = 1.2 >= h_s = 1"}));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables.bounds]\nt_h = [0.2, 1.3]\n"),
                      {"design_variables.bounds.t_h", "2*t_h = 2.6 >= b_s = 2.5"}));
  // h_s fixed at 1.2 in: a t_b up to 0.59 leaves a hollow, 0.6 does not.
  const std::string no_h =
      "[design_variables]\nnames = [\"b_s\", \"t_b\", \"t_h\"]\n[design_variables.bounds]\n";
  EXPECT_NO_THROW(parse_case(with_dv(kBoxbeam, no_h + "t_b = [0.2, 0.59]\n"), kFile));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, no_h + "t_b = [0.2, 0.6]\n"),
                      {"design_variables.bounds.t_b", "2*t_b = 1.2 >= h_s = 1.2", "fixed h_s"}));
  // t_b fixed at 0.3 in: h_s may go down to just above 0.6 in.
  const std::string no_t = "[design_variables]\nnames = [\"h_s\"]\n[design_variables.bounds]\n";
  EXPECT_NO_THROW(parse_case(with_dv(kBoxbeam, no_t + "h_s = [0.61, 1.27]\n"), kFile));
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, no_t + "h_s = [0.6, 1.27]\n"),
                      {"design_variables.bounds.h_s", "2*t_b = 0.6 >= h_s = 0.6", "fixed t_b"}));
  // The paper's bounds with t_b up to 0.50 and h_s down to 1.00 allow exactly no hollow.
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables.bounds]\nt_b = [0.2, 0.5]\n"),
                      {"design_variables.bounds.t_b", "2*t_b = 1 >= h_s = 1"}));
}

TEST(CaseDesignVariablesErrors, BoundsThatMakeTheSectionImplausible) {
  // The element checks of the initial design hold at every bound: EIz = 0.08 scaled by 15 is 1.2,
  // above the bending range [1e-5, 1].
  EXPECT_TRUE(rejects(with_dv(replace(kGeneric, "EIz = 0.0268", "EIz = 0.08"),
                              "[design_variables.bounds]\nEIz_scale = [0.5, 15]\n"),
                      {"design_variables.bounds.EIz_scale", "upper bound 15", "lag stiffness EIz", "1.2"}));
  EXPECT_NO_THROW(parse_case(with_dv(replace(kGeneric, "EIz = 0.0268", "EIz = 0.08"),
                                     "[design_variables.bounds]\nEIz_scale = [0.5, 12]\n"),
                             kFile));
  // y0 = -0.75 puts the c.g. at -0.75 * 0.055 = -0.041, beyond km2 = 0.0247.
  EXPECT_TRUE(rejects(with_dv(kGeneric, "[design_variables.bounds]\ny0 = [-0.75, 0.1]\n"),
                      {"design_variables.bounds.y0", "lower bound -0.75", "radius of gyration"}));
  // h_s = 3 in does not fit in 25 % of the chord, 0.055 * 193 in (no [aero]: the default chord).
  EXPECT_TRUE(rejects(with_dv(kBoxbeam, "[design_variables.bounds]\nh_s = [1.0, 3.0]\n"),
                      {"design_variables.bounds.h_s", "upper bound 3", "thickness"}));
}

TEST(CaseDesignVariablesErrors, RemeshRefusesASelectionOfElements) {
  const std::string uniform = replace(kGeneric, "m_ns = [0.0, 0.0, 0.01, 0.02]", "m_ns = 0.01");
  const CaseInput picked = parse_case(with_dv(uniform, "[design_variables]\nelements = [1, 2]\n"), kFile);
  EXPECT_TRUE(throws_input_error([&] { with_elements(picked, 8); }, kFile,
                                 {"design_variables.elements", "4-element mesh", "now has 8", "--elements"}));
  EXPECT_NO_THROW(with_elements(picked, 4));  // the same mesh: the selection still means the same
  // Without `elements` the selection follows the new mesh: every element.
  const CaseInput all = parse_case(with_dv(uniform, "[design_variables]\nnames = [\"m_ns\"]\n"), kFile);
  EXPECT_EQ(free_elements(with_elements(all, 8)), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Flight conditions and the free-stream speed

const std::string kConditions = R"(
[[flight_conditions]]
name = "hover"
weight = 0.0
advance_ratio = 0.0
CW_over_sigma = 0.06

[[flight_conditions]]
name = "cruise"
flight_speed = 0.3

[optimization]
objective = "worst"

[[optimization.stability]]
roots = "all"

[[optimization.stability]]
roots = ["1L"]
margin = 0.02
conditions = ["cruise"]
)";

TEST(CaseInput, FlightConditionsLayerOverFlightAndTrim) {
  const CaseInput c = parse_case(kGeneric + kConditions, kFile);
  ASSERT_EQ(c.conditions.size(), 2u);
  EXPECT_EQ(condition_count(c), 2u);
  const auto& hover = c.conditions[0];
  EXPECT_EQ(hover.name, "hover");
  EXPECT_EQ(hover.weight, 0.0);
  EXPECT_EQ(hover.flight.advance_ratio, 0.0);
  EXPECT_FALSE(hover.flight.flight_speed);
  EXPECT_EQ(hover.trim.CW_over_sigma, 0.06);
  EXPECT_EQ(hover.trim.theta0_deg, 10.0);  // from [trim]
  const auto& cruise = c.conditions[1];
  EXPECT_EQ(cruise.weight, 1.0);
  ASSERT_TRUE(cruise.flight.flight_speed);  // hides [flight]'s advance_ratio
  EXPECT_EQ(*cruise.flight.flight_speed, 0.3);
  EXPECT_EQ(cruise.trim.CW_over_sigma, 0.08);
  const CaseInput one = condition_case(c, 1);
  EXPECT_EQ(one.condition, "cruise");
  EXPECT_TRUE(one.conditions.empty());
  EXPECT_EQ(*one.flight->flight_speed, 0.3);
  EXPECT_EQ(condition_index(c, "cruise"), 1u);
  EXPECT_TRUE(throws_input_error([&] { condition_index(c, "climb"); }, kFile, {"climb", "hover, cruise"}));
  EXPECT_EQ(c.optimization.objective, ConditionObjective::worst);
  ASSERT_EQ(c.optimization.stability.size(), 2u);
  EXPECT_EQ(c.optimization.stability[0].label, "");  // every root
  EXPECT_TRUE(c.optimization.stability[0].conditions.empty());
  EXPECT_EQ(c.optimization.stability[1].label, "1L");
  EXPECT_EQ(c.optimization.stability[1].margin, 0.02);
  EXPECT_EQ(c.optimization.stability[1].conditions, std::vector<std::string>{"cruise"});
}

TEST(CaseInput, FlightConditionsAndSpeedsRefusedWithTheirKey) {
  const std::string text = kGeneric + kConditions;
  // A condition's bad key keeps its own line; a bad [trim] key seen under a condition keeps [trim]'s.
  const std::string bad = replace(text, "CW_over_sigma = 0.06", "CW_over_sigma = 0.6");
  EXPECT_TRUE(
      rejects(bad, {at_line(line_of(bad, "CW_over_sigma = 0.6")), "flight_conditions[0].CW_over_sigma"}));
  const std::string bad_trim = replace(text, "theta0_deg = 10", "theta0_deg = 100");
  EXPECT_TRUE(rejects(bad_trim, {at_line(line_of(bad_trim, "theta0_deg = 100")), "trim.theta0_deg"}));
  EXPECT_TRUE(rejects(replace(text, "flight_speed = 0.3", "flight_speed = 0.3\nadvance_ratio = 0.2"),
                      {"flight_conditions[1].flight_speed", "not allowed with advance_ratio"}));
  EXPECT_TRUE(rejects(replace(kGeneric, "advance_ratio = 0.3", "flight_speed = 0.3\nadvance_ratio = 0.3"),
                      {"flight.flight_speed", "not allowed with advance_ratio"}));
  EXPECT_TRUE(
      rejects(replace(kGeneric, "advance_ratio = 0.3", ""), {"flight.advance_ratio", "or flight_speed"}));
  EXPECT_TRUE(rejects(replace(text, "name = \"cruise\"", "name = \"hover\""), {"given twice"}));
  EXPECT_TRUE(rejects(replace(text, "name = \"cruise\"", "name = \"cru ise\""), {"not a condition name"}));
  EXPECT_TRUE(rejects(replace(text, "conditions = [\"cruise\"]", "conditions = [\"climb\"]"),
                      {"optimization.stability[1].conditions", "unknown flight condition \"climb\""}));
  EXPECT_TRUE(rejects(replace(text, "roots = \"all\"", "roots = \"some\""), {"expected \"all\""}));
  EXPECT_TRUE(
      rejects(replace(text, "objective = \"worst\"", "objective = \"best\""), {"optimization.objective"}));
  EXPECT_TRUE(rejects(replace(text, "name = \"cruise\"", "name = \"cruise\"\nlock_number = 6"),
                      {"flight_conditions[1].lock_number", "unknown key"}));
  EXPECT_TRUE(rejects(replace(replace(text, "weight = 0.0", "weight = 0.0"), "flight_speed = 0.3",
                              "flight_speed = 0.3\nweight = 0"),
                      {"flight_conditions", "at least one must weigh"}));
}
