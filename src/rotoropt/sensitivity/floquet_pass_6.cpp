// The tangent passes over a Jet of 6 stability coordinates (floquet_core.hpp).
#include "rotoropt/sensitivity/floquet_pass.hpp"

namespace rotoropt::sensitivity::floquet {

template void tangent_pass<6, 4>(const PassInput&, Chunk, int, int, TangentJacobian&);
template void tangent_pass<6, 8>(const PassInput&, Chunk, int, int, TangentJacobian&);
template void tangent_pass<6, 16>(const PassInput&, Chunk, int, int, TangentJacobian&);
template void tangent_pass<6, 30>(const PassInput&, Chunk, int, int, TangentJacobian&);
template void second_order_pass<6>(const PassInput&, Chunk, TangentSecondOrder&);

}  // namespace rotoropt::sensitivity::floquet
