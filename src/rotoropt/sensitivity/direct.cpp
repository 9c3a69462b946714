#include "rotoropt/sensitivity/direct.hpp"

#include <stdexcept>

namespace rotoropt::sensitivity {

// Placeholder while the direct method is written (issue 10); replaced in the next commits.
Eigen::MatrixXd direct_gradient(const pipeline::Problem&, const pipeline::Analysis&, const std::vector<int>&,
                                const std::vector<std::string>&, std::vector<std::pair<std::string, double>>&) {
  throw std::logic_error("sensitivity: the direct method is not built yet");
}

}  // namespace rotoropt::sensitivity
