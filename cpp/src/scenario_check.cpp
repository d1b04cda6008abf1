// What load_scenario checks beyond each key's own range: that the controller, and with it the
// reference, the MPC, the safety filter and the detour planner, can be built from the scenario for
// its model and scheme, and that the simulation's clock fits its period. Every rule a component
// enforces (an arc the articulation limit cannot take, gains for a point's relative degree, ...) is so
// refused when the file is read, as a ScenarioError in the file's words, not later by a constructor.
#include <memory>
#include <stdexcept>

#include "mcbf/controller.hpp"
#include "mcbf/sim/plant.hpp"

namespace mcbf::detail {

namespace {
template <class Model>
void build(const Scenario& s) {
  // On the heap: a controller holds its fixed-size workspaces inline.
  const auto controller = std::make_unique<Controller<Model>>(s, s.safety.scheme);
  const PlantClock clock(s, controller->period());
  (void)clock;
}
}  // namespace

void check_buildable(const Scenario& s) {
  try {
    if (s.model == ModelKind::kMsttr) build<Msttr>(s);
    else build<Ssttr>(s);
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
}

}  // namespace mcbf::detail
