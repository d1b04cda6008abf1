// 03 — a shipped scenario with a few values changed, simulated in closed loop (the controller at its
// period, the plant integrated with RK4 in between), and the run summarised.
// Twin: 03_scenario_overrides.py.

#include <cstdio>
#include <exception>
#include <string>

#include <mcbf/mcbf.hpp>

namespace {

/// A scenario edited in C++ is only plain data: writing it out and parsing it again checks every
/// value as if it had been written in a file (the text round trip is exact).
mcbf::Scenario validated(const mcbf::Scenario& edited) {
  return mcbf::parse_scenario(mcbf::to_toml(edited), edited.source + " (edited)");
}

}  // namespace

int main() try {
  const mcbf::Scenario shipped = mcbf::load_scenario("turn90");
  mcbf::Scenario scenario = shipped;
  scenario.obstacles[0].radius = 2.5;  // a bigger disc on the inside of the turn
  scenario.obstacles[1].y = -1.5;      // the other one 1 m closer to the approach straight
  scenario.reference.speed = 3.0;      // cruise at 3 m/s instead of 4
  scenario = validated(scenario);
  std::printf("scenario: %s\n", scenario.source.c_str());

  // The model is a template argument (mcbf::simulate(scenario, model_kind, scheme) picks it at run
  // time, at the cost of compiling both); the scheme is the scenario's.
  const mcbf::SimulationLog run = mcbf::simulate<mcbf::Msttr>(scenario, scenario.safety.scheme);
  // clearance: one row per recorded sample, the closest obstacle per body (tractor, trailer) [m].
  const double tractor = run.clearance.col(0).minCoeff(), trailer = run.clearance.col(1).minCoeff();
  const bool collided = tractor < 0.0 || trailer < 0.0;
  const long last = run.t.size() - 1;
  std::printf("%s, %s: collided: %s, closest approach tractor %.2f m, trailer %.2f m\n", run.model.c_str(),
              run.scheme.c_str(), collided ? "yes" : "no", tractor, trailer);
  std::printf("%ld control steps, %d relaxed; tractor at (%.2f, %.2f) m at t = %.1f s\n",
              static_cast<long>(run.control_t.size()), run.relaxed.sum(), run.x(last, 0), run.x(last, 1), run.t[last]);
  // The largest |u_i| applied over the run against its bound (to the controller's own 1e-9 relative).
  const Eigen::VectorXd peak_input = run.u_safe.cwiseAbs().colwise().maxCoeff().transpose();
  const bool within_bounds = (peak_input.array() <= run.input_max.array() * (1.0 + 1e-9)).all();

  // A wrong value is refused with the file, the key and what was expected.
  bool refused = false;
  try {
    mcbf::Scenario wrong = shipped;
    wrong.obstacles[0].radius = -1.0;
    validated(wrong);
  } catch (const mcbf::ScenarioError& e) {
    std::printf("refused: %s\n", e.what());
    refused = std::string(e.what()).find("obstacles[0].radius") != std::string::npos;
  }

  // What "it worked" means here: the edits were kept, the run kept clear of both obstacles within the
  // input bounds, and the wrong value was refused.
  const bool ok =
      scenario.obstacles[0].radius == 2.5 && scenario.reference.speed == 3.0 && !collided && within_bounds && refused;
  if (!ok) {
    std::fprintf(stderr, "03_scenario_overrides: unexpected result\n");
    return 1;
  }
  return 0;
} catch (const std::exception& e) {  // a scenario that cannot be read, or does not fit the model
  std::fprintf(stderr, "03_scenario_overrides: %s\n", e.what());
  return 2;
}
