// The tangent passes over a Jet of 18 stability coordinates (floquet_core.hpp).
#include "rotoropt/sensitivity/floquet_pass.hpp"

ROTOROPT_FLOQUET_PASSES(18)
