#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
static_assert(run_seed(1, 5, 0) != run_seed(1, 5, 1), "repetitions get distinct seeds");
static_assert(run_seed(1, 5, 0) < (std::uint64_t{1} << 53), "seeds survive JSON doubles");
}  // namespace endoswarm::sim
