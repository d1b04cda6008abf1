// Python bindings of the LTV-MPC (mpc.hpp). `LtvMpc(model, horizon=5, ...)` returns one of the
// compiled instantiations: Msttr and Ssttr with N = 5 (the paper's) and N = 20.
// step(t, x, reference, u_prev=None) returns an MpcResult; qp() gives the condensed QP of the last
// step (H, g, lb, ub, C, l, u) for tests; time_steps() times step() in C++ with the steady clock.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <memory>
#include <string>

#include "convert.hpp"
#include "mcbf/tracking/mpc.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::MpcStatus;

/// A result copied out of the controller, with time along the first axis of every array.
struct PyMpcResult {
  MpcStatus status;
  mcbf::QpStatus qp_status;
  int qp_iterations;
  Eigen::VectorXd u;
  Eigen::MatrixXd states, inputs, reference_states, reference_inputs;
  double cost, duration_us;
};

template <class Mpc>
PyMpcResult copy_result(const typename Mpc::Result& r) {
  return PyMpcResult{r.status,
                     r.qp_status,
                     r.qp_iterations,
                     r.u,
                     r.states.transpose(),
                     r.inputs.transpose(),
                     r.reference_states.transpose(),
                     r.reference_inputs.transpose(),
                     r.cost,
                     r.duration_us};
}

template <int N>
Eigen::MatrixXd weight_arg(const py::object& obj, const char* name, const Eigen::MatrixXd& fallback) {
  if (obj.is_none()) return fallback;
  auto a = py::array_t<double, py::array::forcecast>::ensure(obj);
  if (a && a.ndim() == 1) return Eigen::VectorXd(mcbf::bindings::vector_arg<N>(obj, name)).asDiagonal();
  return mcbf::bindings::matrix_arg(obj, name, N, N);
}

template <class Model, int N>
void bind_mpc(py::module_& m, const std::string& name) {
  using Mpc = mcbf::LtvMpc<Model, N>;
  constexpr int nx = Model::kNx, nu = Model::kNu;
  py::class_<Mpc> c(m, name.c_str(), "LTV-MPC of eq. (31) (mpc.hpp); build it with mcbf.LtvMpc(model, ...).");
  c.attr("horizon") = N;
  auto u_prev_of = [](const py::object& u_prev, typename Model::Input& storage) -> const typename Model::Input* {
    if (u_prev.is_none()) return nullptr;
    storage = mcbf::bindings::vector_arg<nu>(u_prev, "u_prev");
    return &storage;
  };
  c.def(
      "step",
      [u_prev_of](Mpc& mpc, double t, py::handle x, const mcbf::Reference<Model>& ref, const py::object& u_prev) {
        typename Model::Input up;
        const typename Model::Input* p = u_prev_of(u_prev, up);
        return copy_result<Mpc>(mpc.step(t, mcbf::bindings::vector_arg<nx>(x, "x", true), ref, p));
      },
      py::arg("t"), py::arg("x"), py::arg("reference"), py::arg("u_prev") = py::none(),
      "One control period from the measured state x at time t. u_prev: the input applied over the last period "
      "(the SSTTR's rate limit; None at the first step). A non-finite x gives status INVALID_STATE.");
  c.def(
      "step_with",
      [u_prev_of](Mpc& mpc, py::handle x, py::handle x_ref, py::handle u_ref, const py::object& u_prev) {
        typename Model::Input up;
        const typename Model::Input* p = u_prev_of(u_prev, up);
        const typename Mpc::ReferenceStates xr = mcbf::bindings::matrix_arg(x_ref, "x_ref", N + 1, nx).transpose();
        const typename Mpc::ReferenceInputs ur = mcbf::bindings::matrix_arg(u_ref, "u_ref", N, nu).transpose();
        return copy_result<Mpc>(mpc.step(mcbf::bindings::vector_arg<nx>(x, "x", true), xr, ur, p));
      },
      py::arg("x"), py::arg("x_ref"), py::arg("u_ref"), py::arg("u_prev") = py::none(),
      "step() with the reference given: x_ref (N+1, nx) at t + k ts, u_ref (N, nu).");
  c.def("reset", &Mpc::reset, "Forget the previous plan and the QP warm start.");
  c.def(
      "qp",
      [](const Mpc& mpc) {
        const auto& p = mpc.problem();
        const int n = p.num_vars, r = p.num_rows;
        py::dict d;
        d["H"] = Eigen::MatrixXd(p.H.topLeftCorner(n, n));
        d["g"] = Eigen::VectorXd(p.g.head(n));
        d["lb"] = Eigen::VectorXd(p.lb.head(n));
        d["ub"] = Eigen::VectorXd(p.ub.head(n));
        d["C"] = Eigen::MatrixXd(p.C.topLeftCorner(r, n));
        d["l"] = Eigen::VectorXd(p.l.head(r));
        d["u"] = Eigen::VectorXd(p.u.head(r));
        d["num_rate_rows"] = mpc.num_rate_rows();
        d["num_state_rows"] = mpc.num_state_rows();
        return d;
      },
      "The condensed QP of the last step as solved: min 1/2 z'Hz + g'z, lb <= z <= ub, l <= C z <= u, with "
      "z = [u_0; ...; u_{N-1}]. Rows: the rate rows first, then the state bounds (dropped after a relaxation).");
  c.def(
      "ltv",
      [](const Mpc& mpc, int k) {
        if (k < 0 || k >= N)
          throw py::index_error("k = " + std::to_string(k) + ": expected 0 <= k < " + std::to_string(N));
        const auto& l = mpc.ltv(k);
        return py::make_tuple(l.A, l.B, l.c);
      },
      py::arg("k"), "(A_k, B_k, c_k) of the last step's linearisation.");
  c.def(
      "time_steps",
      [](Mpc& mpc, const std::vector<double>& t, py::handle states, const mcbf::Reference<Model>& ref,
         const py::object& u_prevs, int repeats) {
        const Eigen::MatrixXd x = mcbf::bindings::matrix_arg(states, "states", static_cast<int>(t.size()), nx);
        Eigen::MatrixXd up;
        if (!u_prevs.is_none()) up = mcbf::bindings::matrix_arg(u_prevs, "u_prevs", static_cast<int>(t.size()), nu);
        if (repeats < 1) throw py::value_error("repeats = " + std::to_string(repeats) + ": expected >= 1");
        Eigen::MatrixXd us(repeats, t.size());
        for (int r = 0; r < repeats; ++r) {
          mpc.reset();
          for (int i = 0; i < static_cast<int>(t.size()); ++i) {
            const typename Model::State xi = x.row(i).transpose();
            typename Model::Input ui;
            const bool has_u = !u_prevs.is_none() && i > 0;
            if (has_u) ui = up.row(i).transpose();
            const auto start = std::chrono::steady_clock::now();
            mpc.step(t[i], xi, ref, has_u ? &ui : nullptr);
            us(r, i) = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
          }
        }
        return us;
      },
      py::arg("times"), py::arg("states"), py::arg("reference"), py::arg("u_prevs") = py::none(),
      py::arg("repeats") = 1,
      "Replays step() over recorded (t, x[, u_prev]) and returns the wall time of each call [us], shape "
      "(repeats, len(times)), measured in C++ with the steady clock (linearise + condense + solve). "
      "u_prevs[i] is the input applied before step i.");
}

template <class Model, int N>
py::object make_mpc(const Model& model, const mcbf::LtvMpcSettings<Model>& s) {
  return py::cast(std::make_unique<mcbf::LtvMpc<Model, N>>(model, s));
}

template <class Model>
void def_factory(py::module_& m) {
  constexpr int nx = Model::kNx, nu = Model::kNu;
  m.def(
      "LtvMpc",
      [](const Model& model, int horizon, double ts, const py::object& q, const py::object& p, const py::object& r,
         bool state_bounds, bool consistent_offsets, int max_iterations, double tolerance, bool warm_start) {
        mcbf::LtvMpcSettings<Model> s;
        s.ts = ts;
        s.q = weight_arg<nx>(q, "q", s.q);
        s.p = weight_arg<nx>(p, "p", s.p);
        s.r = weight_arg<nu>(r, "r", s.r);
        s.state_bounds = state_bounds;
        s.consistent_offsets = consistent_offsets;
        s.qp.max_iterations = max_iterations;
        s.qp.tolerance = tolerance;
        s.qp.warm_start = warm_start;
        if (horizon == 5) return make_mpc<Model, 5>(model, s);
        if (horizon == 20) return make_mpc<Model, 20>(model, s);
        throw py::value_error(
            "horizon = " + std::to_string(horizon) +
            ": this build has the horizons 5 and 20 (instantiate LtvMpc<Model, N> in C++ for others)");
      },
      py::arg("model"), py::arg("horizon") = 5, py::arg("ts") = 0.2, py::arg("q") = py::none(),
      py::arg("p") = py::none(), py::arg("r") = py::none(), py::arg("state_bounds") = true,
      py::arg("consistent_offsets") = false, py::arg("max_iterations") = mcbf::QpSettings{}.max_iterations,
      py::arg("tolerance") = mcbf::QpSettings{}.tolerance, py::arg("warm_start") = true,
      "The LTV-MPC of eq. (31) for `model` (Msttr or Ssttr). q, p, r: diagonals (1-D) or matrices (2-D); "
      "None = the paper's. consistent_offsets=True uses c_k from the exact reference (no Euler bias; mpc.hpp).");
}

}  // namespace

MCBF_BINDING(50, mpc) {
  py::enum_<MpcStatus>(m, "MpcStatus", "Outcome of an MPC step (mpc.hpp).")
      .value("OK", MpcStatus::kOk)
      .value("STATE_BOUNDS_RELAXED", MpcStatus::kStateBoundsRelaxed)
      .value("FALLBACK_PREVIOUS", MpcStatus::kFallbackPrevious)
      .value("FALLBACK_REFERENCE", MpcStatus::kFallbackReference)
      .value("INVALID_STATE", MpcStatus::kInvalidState)
      .value("INVALID_ARGUMENT", MpcStatus::kInvalidArgument);
  py::class_<PyMpcResult>(m, "MpcResult", "One MPC step: u (the input to apply), the plan and the reference tracked.")
      .def_readonly("status", &PyMpcResult::status)
      .def_property_readonly("status_name", [](const PyMpcResult& r) { return std::string(mcbf::to_string(r.status)); })
      .def_readonly("qp_status", &PyMpcResult::qp_status)
      .def_readonly("qp_iterations", &PyMpcResult::qp_iterations)
      .def_readonly("u", &PyMpcResult::u, "u_nom, shape (nu,)")
      .def_readonly("states", &PyMpcResult::states, "predicted x_0..x_N, shape (N+1, nx)")
      .def_readonly("inputs", &PyMpcResult::inputs, "planned u_0..u_{N-1}, shape (N, nu)")
      .def_readonly("reference_states", &PyMpcResult::reference_states, "x_r at t + k ts, shape (N+1, nx)")
      .def_readonly("reference_inputs", &PyMpcResult::reference_inputs, "u_r at t + k ts, shape (N, nu)")
      .def_readonly("cost", &PyMpcResult::cost, "eq. (31) at the plan (NaN for a fallback)")
      .def_readonly("duration_us", &PyMpcResult::duration_us, "wall time of the C++ step [us]")
      .def("__repr__", [](const PyMpcResult& r) {
        return "MpcResult(status=" + std::string(mcbf::to_string(r.status)) +
               ", qp_status=" + mcbf::to_string(r.qp_status) + ", qp_iterations=" + std::to_string(r.qp_iterations) +
               ")";
      });
  bind_mpc<mcbf::Msttr, 5>(m, "LtvMpcMsttr5");
  bind_mpc<mcbf::Msttr, 20>(m, "LtvMpcMsttr20");
  bind_mpc<mcbf::Ssttr, 5>(m, "LtvMpcSsttr5");
  bind_mpc<mcbf::Ssttr, 20>(m, "LtvMpcSsttr20");
  def_factory<mcbf::Msttr>(m);
  def_factory<mcbf::Ssttr>(m);
}
