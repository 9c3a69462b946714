#include "rotoropt/sensitivity/floquet_sensitivity.hpp"

#include <stdexcept>

namespace rotoropt::sensitivity {

// Placeholder while the Floquet-root derivatives are written (issue 10); replaced in the next commits.
std::vector<RootSensitivity> floquet_root_sensitivity(const stability::PerturbationModel&,
                                                      const stability::FloquetResult&,
                                                      const BladeModelSensitivity&,
                                                      const std::vector<BaseStateDerivative>&) {
  throw std::logic_error("sensitivity: the Floquet-root derivatives are not built yet");
}

}  // namespace rotoropt::sensitivity
