// The controller, its safety filter and MPC, and the simulator for the MSTTR, compiled here once at the
// default sizes (the headers declare them `extern template`): a user's translation unit that runs a
// controller compiles its own code only, not the step's. One file per model: they compile in parallel.
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/sim/simulator.hpp"
#include "mcbf/tracking/mpc.hpp"

namespace mcbf {

template class SafetyFilter<Msttr, kObstacleCapacity>;
template class LtvMpc<Msttr, 5>;
template class Controller<Msttr>;
template SimulationLog simulate<Msttr, kObstacleCapacity>(const Scenario&, SafetyScheme);

}  // namespace mcbf
