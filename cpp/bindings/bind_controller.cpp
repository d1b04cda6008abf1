// The controller in Python: Controller(scenario, model=None, scheme=None).step(t, x, obstacles) -> Command.
// The same C++ object a vehicle would run; Python only converts arguments and results.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "convert.hpp"
#include "mcbf/controller.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using namespace mcbf;

template <class Model>
py::dict command_dict(const Controller<Model>& c, const Command<Model>& cmd) {
  py::dict d;
  d["u_safe"] = Eigen::VectorXd(cmd.u_safe);
  d["u_nom"] = Eigen::VectorXd(cmd.u_nom);
  d["setpoint"] = Eigen::VectorXd(cmd.setpoint);
  d["setpoint_valid"] = cmd.setpoint_valid;
  d["period"] = cmd.period;
  d["status"] = cmd.status;
  d["status_name"] = to_string(cmd.status);
  d["fail_safe"] = is_fail_safe(cmd.status);
  d["mpc_status"] = to_string(cmd.mpc_status);
  d["filter_status"] = to_string(cmd.filter_status);
  d["mpc_ran"] = cmd.mpc_ran;
  d["filtered"] = cmd.filtered;
  d["guarantee_holds"] = cmd.guarantee_holds;
  d["uncertainty_exceeded"] = cmd.uncertainty_exceeded;
  d["guarantee_covers_uncertainty"] = cmd.guarantee_covers_uncertainty;
  d["mpc_iterations"] = cmd.mpc_iterations;
  d["filter_iterations"] = cmd.filter_iterations;
  d["mpc_time_us"] = cmd.mpc_time_us;
  d["filter_time_us"] = cmd.filter_time_us;
  d["step_time_us"] = cmd.step_time_us;
  d["lookahead_samples"] = cmd.lookahead_samples;
  d["reference_time"] = cmd.reference_time;
  d["progress"] = cmd.progress;
  d["path_distance"] = cmd.path_distance;
  d["finished"] = cmd.finished;
  d["blocked"] = cmd.blocked;
  d["stalled_for"] = cmd.stalled_for;
  std::vector<std::string> blocking;
  blocking.reserve(cmd.num_blocking);
  for (int i = 0; i < cmd.num_blocking; ++i) blocking.push_back(c.filter().barrier_name(cmd.blocking[i]));
  d["blocking"] = blocking;
  d["on_detour"] = cmd.on_detour;
  d["detour_offset"] = cmd.detour_offset;
  d["path_obstructed"] = cmd.path_obstructed;
  d["no_detour"] = cmd.no_detour;
  d["held"] = cmd.held;
  if (cmd.filtered) {
    const auto& r = c.filter_result();
    std::vector<std::string> names;
    Eigen::VectorXd h(r.num_barriers), margin(r.num_barriers);
    for (int i = 0; i < r.num_barriers; ++i) {
      names.push_back(c.filter().barrier_name(r.barriers[i].id));
      h[i] = r.barriers[i].h;
      margin[i] = r.barriers[i].margin;
    }
    d["barrier_names"] = names;
    d["barrier_values"] = h;
    d["barrier_margins"] = margin;
    d["slack"] = r.slack;
  }
  return d;
}

template <class Model>
void bind_controller(py::module_& m, const char* name) {
  using C = Controller<Model>;
  py::class_<C>(m, name, "Reference + LTV-MPC + multi-CBF safety filter for one model (see mcbf.Controller).")
      .def(py::init([](const Scenario& s, SafetyScheme scheme) {
             try {
               return new C(s, scheme);
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("scenario"), py::arg("scheme"))
      .def(
          "step",
          [](C& c, double t, py::handle x, py::handle obstacles, bool strict) {
            const auto xs = mcbf::bindings::vector_arg<Model::kNx>(x, "x", !strict);
            if (strict && !std::isfinite(t))
              throw py::value_error("t = " + std::to_string(t) + ": expected a finite time");
            const std::vector<Obstacle> obs =
                mcbf::bindings::obstacles_arg(obstacles, C::kCapacity, "the controller", strict);
            const Command<Model>& cmd = c.step(t, xs, ObstacleView{obs.data(), static_cast<int>(obs.size())});
            return command_dict(c, cmd);
          },
          py::arg("t"), py::arg("x"), py::arg("obstacles") = py::none(), py::arg("strict") = true,
          "One control step at time t [s] with state x and obstacles (a list of Obstacle or an (n, 3) / (n, 5)\n"
          "array). Returns the command as a dict (u_safe, u_nom, status, statuses, iterations, times, barrier\n"
          "values and margins). strict=True refuses a non-finite t or x, and an obstacle that is not finite, has\n"
          "radius <= 0 or is beyond the capacity, with ValueError; strict=False hands them to the controller as a\n"
          "vehicle would: a bad state gets the fail-safe command (INVALID_STATE), bad obstacles are ignored\n"
          "(INVALID_OBSTACLE), too many are filtered against the nearest (TOO_MANY_OBSTACLES).")
      .def(
          "fail_safe_command", [](C& c) { return command_dict(c, c.fail_safe_command(ControllerStatus::kStaleState)); },
          "The fail-safe command a watchdog sends when the state stream is stale (brake to a stop, steering held).")
      .def("plan", &C::plan,
           "With detour.deferred (the default): the look-ahead (detour check and candidates) of the last step, once\n"
           "its command is out; returns the samples examined (0: nothing new to answer, or not deferred). Call it\n"
           "after every step, on this thread or one other.")
      .def("reset", &C::reset, "Forget warm starts, the held nominal input and the last applied input.")
      .def(
          "initial_state", [](const C& c) { return Eigen::VectorXd(c.initial_state()); },
          "The scenario's initial state (the reference at t = 0 moved by its [initial] offsets).")
      .def(
          "reference_state", [](const C& c, double t) { return Eigen::VectorXd(c.reference().state(t)); }, py::arg("t"))
      .def(
          "reference_input", [](const C& c, double t) { return Eigen::VectorXd(c.reference().input(t)); }, py::arg("t"))
      .def_property_readonly("period", &C::period, "the period step() should be called at [s]")
      .def_property_readonly("mpc_period", &C::mpc_period, "the MPC's T_s [s]")
      .def_property_readonly("reference_duration", [](const C& c) { return c.reference().duration(); })
      .def_property_readonly_static("capacity", [](py::object) { return C::kCapacity; });
}

}  // namespace

MCBF_BINDING(55, controller) {
  py::enum_<ControllerStatus>(m, "ControllerStatus", "Status of one controller step (most severe wins).")
      .value("OK", ControllerStatus::kOk)
      .value("MPC_FALLBACK", ControllerStatus::kMpcFallback)
      .value("RELAXED", ControllerStatus::kRelaxed)
      .value("INVALID_OBSTACLE", ControllerStatus::kInvalidObstacle)
      .value("TOO_MANY_OBSTACLES", ControllerStatus::kTooManyObstacles)
      .value("FILTER_FAILURE", ControllerStatus::kFilterFailure)
      .value("INVALID_STATE", ControllerStatus::kInvalidState)
      .value("STALE_STATE", ControllerStatus::kStaleState)
      .value("BLOCKED", ControllerStatus::kBlocked)
      .value("BACKUP", ControllerStatus::kBackup);
  m.def("controller_status_names", [] {
    std::vector<std::string> names;
    names.reserve(kNumControllerStatuses);
    for (int i = 0; i < kNumControllerStatuses; ++i) names.emplace_back(to_string(static_cast<ControllerStatus>(i)));
    return names;
  });

  m.def(
      "backup_outcome_names",
      [] {
        std::vector<std::string> names;
        for (int i = 0; i < kNumBackupOutcomes; ++i) names.emplace_back(to_string(static_cast<BackupOutcome>(i)));
        return names;
      },
      "What the backup check did at a step, by its index in a log's `backup` column.");
  bind_controller<Msttr>(m, "ControllerMsttr");
  bind_controller<Ssttr>(m, "ControllerSsttr");
  m.def(
      "filter_points",
      [](const Scenario& s, py::object model, py::object scheme) {
        const ModelKind mk = model.is_none() ? s.model : model.cast<ModelKind>();
        const SafetyScheme sk = scheme.is_none() ? s.safety.scheme : scheme.cast<SafetyScheme>();
        auto points = [&](const auto& m) {
          std::vector<py::tuple> out;
          for (const PointBarrierSpec& p : filter_config(s, m, sk).points)
            out.push_back(py::make_tuple(p.body, p.offset, p.clearance, p.speed_weight));
          return out;
        };
        try {
          return mk == ModelKind::kMsttr ? points(ScenarioModel<Msttr>::make(s))
                                         : points(ScenarioModel<Ssttr>::make(s));
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
      },
      py::arg("scenario"), py::arg("model") = py::none(), py::arg("scheme") = py::none(),
      "The barrier points the safety filter of a scenario keeps clear for its model and scheme (or the ones\n"
      "given): [(body, offset [m], clearance rho [m], speed_weight gamma [s^2])], the filter's own\n"
      "configuration (the ECBF's one tractor disc, no points for scheme none).");
  m.def(
      "Controller",
      [](const Scenario& s, py::object model, py::object scheme) -> py::object {
        const ModelKind mk = model.is_none() ? s.model : model.cast<ModelKind>();
        const SafetyScheme sk = scheme.is_none() ? s.safety.scheme : scheme.cast<SafetyScheme>();
        py::object cls =
            py::module_::import("mcbf._core").attr(mk == ModelKind::kMsttr ? "ControllerMsttr" : "ControllerSsttr");
        return cls(s, sk);
      },
      py::arg("scenario"), py::arg("model") = py::none(), py::arg("scheme") = py::none(),
      "The controller of a scenario (mcbf._core.Scenario) for its model and scheme, or the ones given\n"
      "(ModelKind, SafetyScheme). Call .step(t, x, obstacles) every .period seconds.");
}
