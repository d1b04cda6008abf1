// Python bindings of safety_filter.hpp: the configuration, the paper's configurations, the filter
// for both models (capacity 32 obstacles, relative degree <= 3, <= 4 body points) and its result
// with numpy arrays. Malformed input (shape, NaN, radius <= 0, more obstacles than the capacity)
// is a ValueError here; the C++ statuses for those cases are tested in tests/cpp.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "convert.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::Obstacle;
using mcbf::SafetyFilterConfig;
using mcbf::SafetyStatus;

constexpr int kCapacity = mcbf::kObstacleCapacity;

std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

template <class Filter>
struct PyResult {
  typename Filter::Result r;
  std::vector<std::string> names;
};

template <class Filter>
void bind_filter(py::module_& m, const char* filter_name, const char* result_name) {
  using Model = std::decay_t<decltype(std::declval<Filter>().model())>;
  using Res = PyResult<Filter>;
  constexpr int nx = Model::kNx, nu = Model::kNu, R = Filter::kMaxDegree;
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  auto per_barrier = [](auto getter) {
    return [getter](const Res& res) {
      Eigen::VectorXd v(res.r.num_barriers);
      for (int i = 0; i < res.r.num_barriers; ++i) v[i] = getter(res.r.barriers[i]);
      return v;
    };
  };
  auto per_barrier_flag = [](auto getter) {
    return [getter](const Res& res) {
      py::array_t<bool> v(res.r.num_barriers);
      auto a = v.mutable_unchecked<1>();
      for (int i = 0; i < res.r.num_barriers; ++i) a(i) = getter(res.r.barriers[i]);
      return v;
    };
  };
  auto per_barrier_int = [](auto getter) {
    return [getter](const Res& res) {
      py::array_t<int> v(res.r.num_barriers);
      auto a = v.mutable_unchecked<1>();
      for (int i = 0; i < res.r.num_barriers; ++i) a(i) = getter(res.r.barriers[i]);
      return v;
    };
  };
  using B = typename Filter::Result::Barrier;
  py::class_<Res>(m, result_name, "One safety-filter step: status, safe input, per-barrier and QP diagnostics.")
      .def_property_readonly("status", [](const Res& s) { return s.r.status; })
      .def_property_readonly("status_name", [](const Res& s) { return std::string(mcbf::to_string(s.r.status)); })
      .def_property_readonly(
          "u_safe", [](const Res& s) -> Eigen::VectorXd { return s.r.u_safe; }, "physical input to apply")
      .def_property_readonly(
          "w_safe", [](const Res& s) -> Eigen::VectorXd { return s.r.w_safe; }, "affine input of the QP")
      .def_property_readonly(
          "w_nom", [](const Res& s) -> Eigen::VectorXd { return s.r.w_nom; }, "affine nominal input")
      .def_property_readonly("filtered", [](const Res& s) { return mcbf::is_filtered(s.r.status); })
      .def_property_readonly("guarantee_holds", [](const Res& s) { return s.r.guarantee_holds(); })
      .def_property_readonly("relaxed", [](const Res& s) { return s.r.relaxed; })
      .def_property_readonly(
          "obstacles_relaxed", [](const Res& s) { return s.r.obstacles_relaxed; },
          "the relaxation reached the obstacle rows (the state limits alone could not make it feasible)")
      .def_property_readonly("slack", [](const Res& s) { return s.r.slack; })
      .def_property_readonly("qp_status", [](const Res& s) { return s.r.qp_status; })
      .def_property_readonly("qp_iterations", [](const Res& s) { return s.r.qp_iterations; })
      .def_property_readonly("num_active_rows", [](const Res& s) { return s.r.num_active_rows; })
      .def_property_readonly(
          "num_rows_dropped", [](const Res& s) { return s.r.num_rows_dropped; },
          "barrier rows left out of the QP: every input within the bounds satisfies them")
      .def_property_readonly(
          "bound_sides",
          [](const Res& s) {
            // Model::kNu, not the local nu: the array's constructor takes it by reference (an odr-use,
            // which a lambda without captures cannot make of a local).
            py::array_t<int> v(Model::kNu);
            for (int l = 0; l < Model::kNu; ++l) v.mutable_at(l) = static_cast<int>(s.r.bound_side[l]);
            return v;
          },
          "per input: -1 lower bound active, 1 upper, 0 inactive")
      .def_property_readonly("inside_safety_distance", [](const Res& s) { return s.r.inside_safety_distance; })
      .def_property_readonly("authority_lost", [](const Res& s) { return s.r.authority_lost; })
      .def_property_readonly("in_level_sets", [](const Res& s) { return s.r.in_level_sets; })
      .def_property_readonly("degree_ok", [](const Res& s) { return s.r.degree_ok; })
      .def_property_readonly("gains_theorem_backed", [](const Res& s) { return s.r.gains_theorem_backed; })
      .def_property_readonly("nominal_invalid", [](const Res& s) { return s.r.nominal_invalid; })
      .def_property_readonly("num_obstacles_used", [](const Res& s) { return s.r.num_obstacles_used; })
      .def_property_readonly(
          "backup", [](const Res& s) { return std::string(mcbf::to_string(s.r.backup)); },
          "what the backup check did: off, answer, blend, manoeuvre, committed, unverified, not_run")
      .def_property_readonly(
          "backup_blend", [](const Res& s) { return s.r.backup_blend; },
          "lambda of w = w_next + lambda (w_qp - w_next) applied (1: the QP's answer, 0: the plan's next input)")
      .def_property_readonly(
          "backup_checks", [](const Res& s) { return s.r.backup_checks; },
          "trajectories integrated at this step (at most two)")
      .def_property_readonly(
          "backup_plan_age", [](const Res& s) { return s.r.backup_plan_age; },
          "periods since the applied plan was verified (0: at this step)")
      .def_property_readonly(
          "backup_rejected", [](const Res& s) { return s.r.backup_rejected; },
          "the check's verdict on the QP's answer when it was not applied as is")
      .def_property_readonly(
          "backup_time", [](const Res& s) { return s.r.backup_time; }, "[s] in the backup check")
      .def_property_readonly(
          "qp_time", [](const Res& s) { return s.r.qp_time; }, "[s] in the QP solver(s)")
      .def_property_readonly(
          "total_time", [](const Res& s) { return s.r.total_time; }, "[s] the whole filter step")
      .def_property_readonly("num_barriers", [](const Res& s) { return s.r.num_barriers; })
      .def_readonly("names", &Res::names, "stable barrier names, e.g. 'tractor[0]:obstacle[3]', 'psi_max:upper'")
      .def_property_readonly("h", per_barrier([](const B& b) { return b.h; }))
      .def_property_readonly("b", per_barrier([](const B& b) { return b.b; }))
      .def_property_readonly("margins", per_barrier([](const B& b) { return b.margin; }), "b - a.w_safe")
      .def_property_readonly("multipliers", per_barrier([](const B& b) { return b.multiplier; }))
      .def_property_readonly("authority", per_barrier([](const B& b) { return b.authority; }))
      .def_property_readonly("active", per_barrier_flag([](const B& b) { return b.active; }))
      .def_property_readonly("inside", per_barrier_flag([](const B& b) { return b.inside; }))
      .def_property_readonly("barrier_in_level_sets", per_barrier_flag([](const B& b) { return b.in_level_sets; }))
      .def_property_readonly("barrier_authority_lost", per_barrier_flag([](const B& b) { return b.authority_lost; }))
      .def_property_readonly("barrier_degree_ok", per_barrier_flag([](const B& b) { return b.degree_ok; }))
      .def_property_readonly("degrees", per_barrier_int([](const B& b) { return b.degree; }))
      .def_property_readonly("obstacle_index", per_barrier_int([](const B& b) { return b.id.obstacle; }),
                             "-1 for state limits")
      .def_property_readonly("spec_index", per_barrier_int([](const B& b) { return b.id.spec; }),
                             "index into config.points (obstacle barriers) or config.state_limits")
      .def_property_readonly("is_state_limit",
                             per_barrier_flag([](const B& b) { return b.id.kind == mcbf::BarrierKind::kStateLimit; }))
      .def_property_readonly(
          "A",
          [](const Res& s) {
            RowMatrix a(s.r.num_barriers, static_cast<int>(Model::kNu));
            for (int i = 0; i < s.r.num_barriers; ++i) a.row(i) = s.r.barriers[i].a;
            return a;
          },
          "rows a_i: a_i . w <= b_i (a = -L_g L_f^(r-1) h)")
      .def_property_readonly(
          "derivatives",
          [](const Res& s) {
            RowMatrix d(s.r.num_barriers, R + 1);
            for (int i = 0; i < s.r.num_barriers; ++i)
              for (int j = 0; j <= R; ++j) d(i, j) = s.r.barriers[i].derivatives[j];
            return d;
          },
          "h^(j) along the drift, j = 0..r (NaN above r); shape (num_barriers, MaxDegree + 1)")
      .def_property_readonly(
          "m",
          [](const Res& s) {
            RowMatrix d(s.r.num_barriers, R + 1);
            for (int i = 0; i < s.r.num_barriers; ++i)
              for (int j = 0; j <= R; ++j) d(i, j) = s.r.barriers[i].m[j];
            return d;
          },
          "level functions m^j, j < r (drift); m^r = margin at w_safe; NaN elsewhere")
      .def("__repr__", [](const Res& s) {
        return std::string("SafetyResult(status=") + mcbf::to_string(s.r.status) +
               ", barriers=" + std::to_string(s.r.num_barriers) + ", active=" + std::to_string(s.r.num_active_rows) +
               ", slack=" + num(s.r.slack) + ")";
      });

  auto run = [](Filter& f, py::handle x, py::handle obstacles, py::handle u_nom, bool solve,
                py::handle u_last = py::none()) {
    const typename Model::State xv = mcbf::bindings::vector_arg<nx>(x, "x");
    const std::vector<Obstacle> obs = mcbf::bindings::obstacles_arg(obstacles, kCapacity, "the filter");
    Res res;
    const mcbf::ObstacleView view{obs.data(), static_cast<int>(obs.size())};
    if (solve) {
      const typename Model::Input uv = mcbf::bindings::vector_arg<nu>(u_nom, "u_nom");
      if (u_last.is_none()) {
        f.filter(xv, view, uv, res.r);
      } else {
        const typename Model::Input ul = mcbf::bindings::vector_arg<nu>(u_last, "u_last");
        f.filter(xv, view, uv, res.r, &ul);
      }
    } else {
      f.evaluate(xv, view, res.r);
    }
    for (int i = 0; i < res.r.num_barriers; ++i) res.names.push_back(f.barrier_name(res.r.barriers[i].id));
    return res;
  };

  py::class_<Filter>(m, filter_name, "Multi-CBF safety filter (see mcbf.SafetyFilter).")
      .def(
          "filter",
          [run](Filter& f, py::handle x, py::handle obstacles, py::handle u_nom, py::handle u_last) {
            return run(f, x, obstacles, u_nom, true, u_last);
          },
          py::arg("x"), py::arg("obstacles"), py::arg("u_nom"), py::arg("u_last") = py::none(),
          "The safe input closest to the physical nominal u_nom, and diagnostics. obstacles: list of Obstacle\n"
          "or array (n, 3)/(n, 5) [x, y, radius(, vx, vy)], positions now. u_last: the input applied over the\n"
          "period before (the backup manoeuvre holds the SSTTR's steering from it); None: the filter's last answer.")
      .def(
          "verify_backup",
          [](Filter& f, py::handle x, py::handle u, py::object manoeuvre) {
            if (!f.backup_enabled())
              throw py::value_error("verify_backup: the filter's config.backup.enabled is false");
            const auto xv = mcbf::bindings::vector_arg<nx>(x, "x");
            const auto uv = mcbf::bindings::vector_arg<nu>(u, "u");
            if (manoeuvre.is_none()) return f.verify_backup(xv, uv);
            const std::string name = manoeuvre.cast<std::string>();
            for (int m = 0; m < mcbf::kNumBackupManoeuvres; ++m)
              if (name == mcbf::to_string(static_cast<mcbf::BackupManoeuvre>(m)))
                return f.verify_backup(xv, uv, static_cast<mcbf::BackupManoeuvre>(m));
            throw py::value_error("verify_backup: manoeuvre = '" + name +
                                  "': expected hold_steering, straighten, turn_left or turn_right");
          },
          py::arg("x"), py::arg("u"), py::arg("manoeuvre") = py::none(),
          "The backup check's verdict on holding the physical input u at x for one period and braking to a stop\n"
          "after it (by any manoeuvre, or the one named), against the obstacles and clearances of the last\n"
          "filter() or evaluate() call.")
      .def_property_readonly("backup_enabled", &Filter::backup_enabled)
      .def(
          "evaluate",
          [run](Filter& f, py::handle x, py::handle obstacles) { return run(f, x, obstacles, py::none(), false); },
          py::arg("x"), py::arg("obstacles"), "Every barrier's values, level sets and rows, without the QP.")
      .def(
          "rows",
          [run](Filter& f, py::handle x, py::handle obstacles) {
            Res res = run(f, x, obstacles, py::none(), false);
            RowMatrix a(res.r.num_barriers, static_cast<int>(Model::kNu));
            Eigen::VectorXd b(res.r.num_barriers);
            for (int i = 0; i < res.r.num_barriers; ++i) {
              a.row(i) = res.r.barriers[i].a;
              b[i] = res.r.barriers[i].b;
            }
            return py::make_tuple(a, b);
          },
          py::arg("x"), py::arg("obstacles"),
          "(A, b) of the barrier rows A w <= b in the affine input w (raw, not normalised): for each point,\n"
          "each obstacle; then each state limit (upper, lower).")
      .def("reset", &Filter::reset, "Forget the QP warm start and the committed plan.")
      .def("forget_plan", &Filter::forget_plan, "Forget the committed plan: the next step verifies from scratch.")
      .def_property_readonly("model", &Filter::model)
      .def_property_readonly("config", &Filter::config)
      .def_property_readonly("capacity", [](const Filter&) { return Filter::kMaxObstacles; })
      .def_property_readonly("point_degrees",
                             [](const Filter& f) {
                               std::vector<int> d;
                               for (int i = 0; i < f.num_points(); ++i) d.push_back(f.point_degree(i));
                               return d;
                             })
      .def_property_readonly("state_limit_degrees",
                             [](const Filter& f) {
                               std::vector<int> d;
                               for (int i = 0; i < f.num_state_limits(); ++i) d.push_back(f.state_limit_degree(i));
                               return d;
                             })
      .def_property_readonly("state_limit_values",
                             [](const Filter& f) {
                               std::vector<double> d;
                               for (int i = 0; i < f.num_state_limits(); ++i) d.push_back(f.state_limit_value(i));
                               return d;
                             })
      .def_property_readonly("slack_penalty", [](const Filter& f) { return f.config().slack_penalty; })
      .def_property_readonly("gains_theorem_backed", &Filter::gains_theorem_backed)
      .def_property_readonly("gain_warnings", &Filter::gain_warnings)
      .def("__repr__", [filter_name](const Filter& f) {
        return std::string(filter_name) + "(points=" + std::to_string(f.num_points()) +
               ", state_limits=" + std::to_string(f.num_state_limits()) +
               ", capacity=" + std::to_string(Filter::kMaxObstacles) + ")";
      });

  m.def(
      "SafetyFilter",
      [](const Model& model, py::object config) {
        const SafetyFilterConfig c = config.is_none() ? mcbf::default_config(model) : config.cast<SafetyFilterConfig>();
        std::unique_ptr<Filter> f;
        try {
          f = std::make_unique<Filter>(model, c);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
        if (!f->gain_warnings().empty()) {
          py::object category = py::module_::import("mcbf._core").attr("GainWarning");
          for (const std::string& w : f->gain_warnings()) PyErr_WarnEx(category.ptr(), w.c_str(), 2);
          if (PyErr_Occurred()) throw py::error_already_set();  // warnings turned into errors
        }
        return f;
      },
      py::arg("model"), py::arg("config") = py::none(),
      "SafetyFilter(model, config=None): the multi-CBF safety filter for an Msttr or Ssttr (config None = the\n"
      "default configuration of the model, its own boxes covered). Capacity: 32 obstacles. Warns (GainWarning)\n"
      "when a gain polynomial has roots that are not real and negative. Raises ValueError naming a bad key, or\n"
      "the body, box and corner that points leave outside their discs.");
}

}  // namespace

MCBF_BINDING(40, safety_filter) {
  m.attr("GainWarning") = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("mcbf._core.GainWarning",
                                "Barrier gains outside Theorem 2: the characteristic polynomial has roots that are not "
                                "real and negative (e.g. the paper's K1 = [1, 2, 2] read as coefficients).",
                                PyExc_UserWarning, nullptr));

  py::enum_<SafetyStatus>(m, "SafetyStatus", "Outcome of a safety-filter step, by severity.")
      .value("OK", SafetyStatus::kOk)
      .value("RELAXED", SafetyStatus::kRelaxed)
      .value("INVALID_NOMINAL", SafetyStatus::kInvalidNominal)
      .value("INVALID_OBSTACLE", SafetyStatus::kInvalidObstacle)
      .value("TOO_MANY_OBSTACLES", SafetyStatus::kTooManyObstacles)
      .value("RELATIVE_DEGREE_MISMATCH", SafetyStatus::kRelativeDegreeMismatch)
      .value("QP_FAILURE", SafetyStatus::kQpFailure)
      .value("INVALID_STATE", SafetyStatus::kInvalidState)
      .value("BACKUP", SafetyStatus::kBackup);

  const SafetyFilterConfig d{};
  py::class_<mcbf::BackupSettings>(m, "BackupSettings",
                                   "The backup check (an input is applied only if holding it for\n"
                                   "one period and braking to a stop after it are verified safe).")
      .def(py::init<>())
      .def_readwrite("enabled", &mcbf::BackupSettings::enabled, "off: the paper's filter")
      .def_readwrite("period", &mcbf::BackupSettings::period, "[s] the input is held this long (the filter's period)")
      .def_readwrite("substep", &mcbf::BackupSettings::substep, "[s] RK4 step of the check (the plant's)")
      .def_readwrite("horizon", &mcbf::BackupSettings::horizon, "[s] the longest manoeuvre checked")
      .def_readwrite("stop_speed", &mcbf::BackupSettings::stop_speed,
                     "[m/s] the manoeuvre counts as stopped below this")
      .def("__repr__", [](const mcbf::BackupSettings& b) {
        return std::string("BackupSettings(enabled=") + (b.enabled ? "True" : "False") + ", period=" + num(b.period) +
               ", substep=" + num(b.substep) + ", horizon=" + num(b.horizon) + ")";
      });
  m.def(
      "stop_jerk",
      [](double v, double a, double period, double jerk_max, double accel_max) {
        return mcbf::stop_jerk(v, a, mcbf::StopLimits{period, jerk_max, accel_max});
      },
      py::arg("v"), py::arg("a"), py::arg("period") = 0.2, py::arg("jerk_max") = 2.5, py::arg("accel_max") = 1.0,
      "The jerk-limited stop's jerk for the period at (v, a): the fastest stop within |J| <= jerk_max,\n"
      "|a| <= accel_max, jerk held per period, that never reverses and ends at v = a = 0 (cbf/stop_law.hpp).");
  m.def(
      "stop_distance",
      [](double v, double a, double period, double jerk_max, double accel_max) {
        return mcbf::stop_distance(v, a, mcbf::StopLimits{period, jerk_max, accel_max});
      },
      py::arg("v"), py::arg("a"), py::arg("period") = 0.2, py::arg("jerk_max") = 2.5, py::arg("accel_max") = 1.0,
      "The distance [m] the jerk-limited stop still travels from (v, a), signed along v.");
  py::class_<mcbf::BackupVerdict>(m, "BackupVerdict", "The backup check's verdict on one trajectory.")
      .def_property_readonly("safe", &mcbf::BackupVerdict::safe)
      .def_property_readonly(
          "violation", [](const mcbf::BackupVerdict& v) { return std::string(mcbf::to_string(v.violation)); },
          "none, obstacle, state_limit, not_stopped, non_finite, reversal")
      .def_readonly("time", &mcbf::BackupVerdict::time, "[s] of the violation, or of the stop when safe")
      .def_readonly("point", &mcbf::BackupVerdict::point, "covering point (obstacle) or state index (state_limit)")
      .def_readonly("obstacle", &mcbf::BackupVerdict::obstacle, "the caller's obstacle index (obstacle)")
      .def_readonly("min_margin", &mcbf::BackupVerdict::min_margin, "[m] least obstacle margin met")
      .def_readonly("substeps", &mcbf::BackupVerdict::substeps, "RK4 steps taken")
      .def_property_readonly(
          "manoeuvre", [](const mcbf::BackupVerdict& v) { return std::string(mcbf::to_string(v.manoeuvre)); },
          "the manoeuvre that verified it (hold_steering, straighten, turn_left, turn_right)")
      .def("__repr__", [](const mcbf::BackupVerdict& v) {
        return std::string("BackupVerdict(") + mcbf::to_string(v.violation) + ", t=" + num(v.time) + ")";
      });

  py::class_<SafetyFilterConfig>(m, "SafetyFilterConfig", "Configuration of the multi-CBF safety filter.")
      .def(py::init<>())
      .def_readwrite("points", &SafetyFilterConfig::points, "list of PointBarrier (assign a new list to change)")
      .def_readwrite("state_limits", &SafetyFilterConfig::state_limits, "list of StateLimit")
      .def_readwrite("weights", &SafetyFilterConfig::weights, "diagonal cost weights on w (empty: ones)")
      .def_readwrite("slack_penalty", &SafetyFilterConfig::slack_penalty)
      .def_readwrite("authority_threshold", &SafetyFilterConfig::authority_threshold)
      .def_readwrite("degree_tolerance", &SafetyFilterConfig::degree_tolerance)
      .def_property(
          "qp_max_iterations", [](const SafetyFilterConfig& c) { return c.qp.max_iterations; },
          [](SafetyFilterConfig& c, int v) { c.qp.max_iterations = v; })
      .def_property(
          "qp_tolerance", [](const SafetyFilterConfig& c) { return c.qp.tolerance; },
          [](SafetyFilterConfig& c, double v) { c.qp.tolerance = v; })
      .def_property(
          "qp_warm_start", [](const SafetyFilterConfig& c) { return c.qp.warm_start; },
          [](SafetyFilterConfig& c, bool v) { c.qp.warm_start = v; })
      .def_readwrite("backup", &SafetyFilterConfig::backup, "the backup check's settings (BackupSettings)")
      .def_property(
          "protected_bodies",
          [](const SafetyFilterConfig& c) {
            return std::vector<bool>(c.protected_bodies.begin(), c.protected_bodies.end());
          },
          [](SafetyFilterConfig& c, const std::vector<bool>& v) {
            if (v.size() != c.protected_bodies.size())
              throw py::value_error("protected_bodies: expected 2 booleans [tractor, trailer], got " +
                                    std::to_string(v.size()));
            std::copy(v.begin(), v.end(), c.protected_bodies.begin());
          },
          "[tractor, trailer]: the bodies whose boxes the points must cover (the filter refuses points that leave\n"
          "part of such a box outside every disc of its body); False: that body is kept clear of nothing")
      .def("__repr__", [](const SafetyFilterConfig& c) {
        return "SafetyFilterConfig(points=" + std::to_string(c.points.size()) +
               ", state_limits=" + std::to_string(c.state_limits.size()) + ", slack_penalty=" + num(c.slack_penalty) +
               ")";
      });
  (void)d;
  m.def(
      "default_safety_config", [](const mcbf::Msttr& md) { return mcbf::default_config(md); }, py::arg("model"),
      "The default multi-CBF configuration for the MSTTR: the model's own boxes covered by equal discs (the\n"
      "footprint covering), gains per relative degree (tractor [1, 2] off its axle, trailer [4, 4]), the speed\n"
      "term where a row cannot brake, the state limits.");
  m.def(
      "default_safety_config", [](const mcbf::Ssttr& md) { return mcbf::default_config(md); }, py::arg("model"),
      "The default multi-CBF configuration for the SSTTR: the model's own boxes covered by equal discs, gains\n"
      "per relative degree (tractor [1] off its axle, trailer [0.5, 0.5]), the speed term, the psi and v limits.");
  m.def(
      "paper_safety_config", [](const mcbf::Msttr& md) { return mcbf::paper_config(md); }, py::arg("model"),
      "The paper's multi-CBF configuration for the MSTTR: the rear axles at rho 3.6 m (nested [1, 2, 2]) and\n"
      "2.0 m (nested [4, 4]), the state limits. Its discs cover only small boxes: SafetyFilter refuses it for a\n"
      "model whose boxes stick out of them.");
  m.def(
      "paper_safety_config", [](const mcbf::Ssttr& md) { return mcbf::paper_config(md); }, py::arg("model"),
      "The paper's multi-CBF configuration for the SSTTR (tractor nested [1, 2], trailer [4, 4], psi and v limits).");
  m.def(
      "ecbf_config", [](const mcbf::Ssttr& md) { return mcbf::ecbf_config(md); }, py::arg("model"),
      "The paper's ECBF baseline for the SSTTR: one tractor barrier (rho 3.6 m), coefficients K'1 = [1, 2];\n"
      "the trailer is not protected.");

  bind_filter<mcbf::SafetyFilter<mcbf::Msttr, kCapacity>>(m, "SafetyFilterMsttr", "SafetyResultMsttr");
  bind_filter<mcbf::SafetyFilter<mcbf::Ssttr, kCapacity>>(m, "SafetyFilterSsttr", "SafetyResultSsttr");
}
