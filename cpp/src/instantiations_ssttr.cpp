// The controller, its safety filter and MPC, and the simulator for the SSTTR, compiled here once at the
// default sizes (the headers declare them `extern template`): a user's translation unit that runs a
// controller compiles its own code only, not the step's. One file per model: they compile in parallel.
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/sim/simulator.hpp"
#include "mcbf/tracking/mpc.hpp"

namespace mcbf {

template class SafetyFilter<Ssttr, kObstacleCapacity>;
template class LtvMpc<Ssttr, 5>;
template class Controller<Ssttr>;
template SimulationLog simulate<Ssttr, kObstacleCapacity>(const Scenario&, SafetyScheme);

}  // namespace mcbf
