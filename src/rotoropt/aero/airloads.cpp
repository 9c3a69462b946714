#include "rotoropt/aero/airloads.hpp"

#include "rotoropt/core/errors.hpp"

namespace rotoropt::aero {

AeroModel make_aero_model(const input::CaseInput& c) {
  if (!c.aero) throw InputError(c.path + ": aero: missing required table (needed for the response analysis)");
  if (!c.flight)
    throw InputError(c.path + ": flight: missing required table (needed for the response analysis)");
  AeroModel a;
  a.lock_number = c.aero->lock_number;
  a.cl_alpha = c.aero->cl_alpha;
  a.cd0 = c.aero->cd0;
  a.cm0 = c.aero->cm0;
  a.chord = c.aero->chord;
  a.solidity = c.aero->solidity;
  a.inflow = c.aero->inflow;
  a.reverse_flow = c.aero->reverse_flow;
  a.advance_ratio = c.flight->advance_ratio;
  if (c.flight->flight_speed) {
    a.free_stream = true;
    a.flight_speed = *c.flight->flight_speed;
  }
  return a;
}

}  // namespace rotoropt::aero
