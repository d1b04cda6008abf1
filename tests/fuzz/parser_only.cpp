// The parser harnesses fuzz the parser: the check at load that builds the scenario's controller
// (cpp/src/scenario_check.cpp) is left out of them, so that they build in seconds under the
// sanitizers. fuzz_scenario_controller links the real check.
#include "scenario_check.hpp"

namespace mcbf::detail {
void check_buildable(const Scenario&) {}
}  // namespace mcbf::detail
