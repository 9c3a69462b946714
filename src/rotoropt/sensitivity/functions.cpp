#include "rotoropt/sensitivity/functions.hpp"

#include <stdexcept>

namespace rotoropt::sensitivity {

// Placeholder while the function table is written (issue 10); replaced in the next commits.
bool is_stability_function(const std::string& name) {
  return name.rfind("alpha_", 0) == 0 || name.rfind("omega_stab_", 0) == 0;
}
FunctionTable function_values(const pipeline::Analysis&) {
  throw std::logic_error("sensitivity: the function table is not built yet");
}
std::vector<std::string> function_names(const pipeline::Analysis&, bool) {
  throw std::logic_error("sensitivity: the function table is not built yet");
}

}  // namespace rotoropt::sensitivity
