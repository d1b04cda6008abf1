// 02 — the loop a vehicle integrator writes: the controller of the shipped scenario "turn90"
// (reference path + LTV-MPC + multi-CBF safety filter) stepped every period with the measured state
// and the obstacles; here an RK4-integrated model plays the vehicle.
// Twin: 02_controller_loop.py.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include <mcbf/mcbf.hpp>

int main() try {
  // A shipped name, or the path of your own scenario file. Throws mcbf::ScenarioError naming the
  // file, the key and the problem when the file is wrong.
  const mcbf::Scenario scenario = mcbf::load_scenario("turn90");
  std::printf("scenario: %s\n", scenario.source.c_str());
  // Everything is built here (allocation, validation); step() then neither allocates nor throws.
  mcbf::Controller<mcbf::Msttr> controller(scenario);

  // The plant: the controller's own model, integrated with RK4 in 20 sub-steps per control period,
  // the input held in between as a vehicle's actuators would.
  const mcbf::Msttr& plant = controller.model();
  const int substeps = 20;
  // A vehicle gets these from its perception at every step; here they are the scenario's (static) discs.
  const mcbf::ObstacleView obstacles{scenario.obstacles.data(), static_cast<int>(scenario.obstacles.size())};

  mcbf::Msttr::State x = controller.initial_state();  // the reference at t = 0 moved by [initial]
  const double period = controller.period();          // [s]: call step() this often
  const int steps = static_cast<int>(std::lround(scenario.simulation.duration / period));
  double closest = std::numeric_limits<double>::infinity();
  int unusual = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * period;
    const mcbf::Command<mcbf::Msttr>& command = controller.step(t, x, obstacles);
    if (command.status != mcbf::ControllerStatus::kOk) ++unusual;  // relaxed, mpc_fallback, ...
    if (k % 25 == 0)
      std::printf("t = %4.1f s  tractor at (%6.2f, %6.2f) m, v = %4.2f m/s, status %s\n", t, x[0], x[1], x[2],
                  mcbf::to_string(command.status));
    // The look-ahead (is the path ahead obstructed, is there a detour), once the command is out: on a
    // vehicle after sending it, or on a thread of its own (plan() and step() never wait for each other).
    controller.plan();
    for (int i = 0; i < substeps; ++i) {
      x = mcbf::rk4_step(plant, x, command.u_safe, period / substeps);
      closest = std::min(closest, mcbf::min_clearance(plant, x, obstacles).distance);
    }
  }

  std::printf("end: tractor at (%.2f, %.2f) m, v = %.2f m/s; closest approach %.2f m; %d of %d steps not ok\n", x[0],
              x[1], x[2], closest, unusual, steps);

  // What "it worked" means here: no body touched an obstacle, and the vehicle stopped at the end of
  // the path, (38, 48) m.
  if (!(closest > 0.0 && std::abs(x[0] - 38.0) < 1.0 && std::abs(x[1] - 48.0) < 1.0 && std::abs(x[2]) < 0.1)) {
    std::fprintf(stderr, "02_controller_loop: unexpected result\n");
    return 1;
  }
  return 0;
} catch (const std::exception& e) {  // a scenario that cannot be read, or does not fit the controller
  std::fprintf(stderr, "02_controller_loop: %s\n", e.what());
  return 2;
}
