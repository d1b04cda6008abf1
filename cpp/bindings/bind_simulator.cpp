// The closed-loop simulator in Python: simulate(scenario, model, scheme) -> dict of numpy arrays,
// which mcbf.simulation turns into a Run. The loop runs in C++; Python only receives the log.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "judged_dict.hpp"
#include "mcbf/sim/simulator.hpp"
#include "registry.hpp"

namespace py = pybind11;

MCBF_BINDING(60, simulator) {
  using namespace mcbf;
  m.def(
      "simulate",
      [](const Scenario& scenario, ModelKind model, SafetyScheme scheme) {
        SimulationLog log;
        {
          py::gil_scoped_release release;
          log = simulate(scenario, model, scheme);
        }
        py::dict d = bindings::judged_dict(log);
        d["scenario"] = log.scenario;
        d["scheme"] = log.scheme;
        d["u_nom"] = log.u_nom;
        d["u_safe"] = log.u_safe;
        d["control_t"] = log.control_t;
        d["status"] = log.status;
        d["mpc_status"] = log.mpc_status;
        d["filter_status"] = log.filter_status;
        d["relaxed"] = log.relaxed;
        d["guarantee"] = log.guarantee;
        d["step_time_us"] = log.step_time_us;
        d["filter_time_us"] = log.filter_time_us;
        d["mpc_time_us"] = log.mpc_time_us;
        d["qp_iterations"] = log.qp_iterations;
        d["reference_time"] = log.reference_time;
        d["progress"] = log.progress;
        d["stalled_for"] = log.stalled_for;
        d["blocked"] = log.blocked;
        d["finished"] = log.finished;
        d["blocking"] = log.blocking;
        d["on_detour"] = log.on_detour;
        d["no_detour"] = log.no_detour;
        d["detour_offset"] = log.detour_offset;
        d["predicted_xy"] = log.predicted_xy;
        d["margins"] = log.margins;
        d["margin_names"] = log.margin_names;
        d["measured_x"] = log.measured_x;
        d["seen_obstacles"] = log.seen_obstacles;
        d["dropped"] = log.dropped;
        d["uncertainty_exceeded"] = log.uncertainty_exceeded;
        d["covered"] = log.covered;
        d["backup"] = log.backup;
        d["backup_checks"] = log.backup_checks;
        d["backup_violation"] = log.backup_violation;
        return d;
      },
      py::arg("scenario"), py::arg("model"), py::arg("scheme"),
      "Simulates a scenario in closed loop (controller + RK4 plant at the scenario's sub-step; the plant,\n"
      "sensing and actuation of its [plant], [sensing], [actuation] tables) and returns\n"
      "the log as a dict of numpy arrays (see mcbf.simulation.simulate for the Run built from it).");
}
