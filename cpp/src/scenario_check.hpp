#pragma once
// The library's check, at load, that a scenario's components can be built (scenario_check.cpp).

#include "mcbf/scenario/scenario.hpp"

namespace mcbf::detail {

/// Builds the scenario's controller (its model, its scheme) and the simulation's clock; throws
/// ScenarioError naming the file and the key of the first rule they refuse.
void check_buildable(const Scenario& scenario);

}  // namespace mcbf::detail
