// The closed-loop simulator in Python: simulate(scenario, model, scheme) -> dict of numpy arrays,
// which mcbf.simulation turns into a Run. The loop runs in C++; Python only receives the log.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "mcbf/simulator.hpp"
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
        py::dict d;
        d["scenario"] = log.scenario;
        d["model"] = log.model;
        d["scheme"] = log.scheme;
        d["state_names"] = log.state_names;
        d["input_names"] = log.input_names;
        d["barrier_names"] = log.barrier_names;
        d["num_obstacles"] = log.num_obstacles;
        d["t"] = log.t;
        d["x"] = log.x;
        d["x_ref"] = log.x_ref;
        d["tractor_pose"] = log.tractor_pose;
        d["trailer_pose"] = log.trailer_pose;
        d["ref_tractor_pose"] = log.ref_tractor_pose;
        d["ref_trailer_pose"] = log.ref_trailer_pose;
        d["u_nom"] = log.u_nom;
        d["u_safe"] = log.u_safe;
        d["barrier"] = log.barrier;
        d["clearance"] = log.clearance;
        d["clearance_per_obstacle"] = log.clearance_per_obstacle;
        d["obstacles"] = log.obstacles;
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
        d["reference_path"] = log.reference_path;
        d["state_max"] = log.state_max;
        d["input_max"] = log.input_max;
        d["gain_warnings"] = log.gain_warnings;
        d["initial_inside_safety_distance"] = log.initial_inside_safety_distance;
        d["initial_in_level_sets"] = log.initial_in_level_sets;
        return d;
      },
      py::arg("scenario"), py::arg("model"), py::arg("scheme"),
      "Simulates a scenario in closed loop (controller + RK4 plant at the scenario's sub-step) and returns\n"
      "the log as a dict of numpy arrays (see mcbf.simulation.simulate for the Run built from it).");
}
