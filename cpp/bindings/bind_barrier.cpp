// Python bindings of gains.hpp and barrier.hpp: the two gain forms, the barrier specifications
// of a safety-filter configuration, and the AD's barrier derivatives for a single point or state
// limit (for tests and for exploring a barrier without a filter).

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "convert.hpp"
#include "mcbf/cbf/barrier.hpp"
#include "mcbf/cbf/config.hpp"
#include "mcbf/cbf/gains.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::Body;
using mcbf::Gains;
using mcbf::Obstacle;
using mcbf::PointBarrierSpec;
using mcbf::StateLimitSpec;

constexpr int kOrder = 4;  // series order of the standalone derivative functions

std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

template <class Series>
py::dict derivatives_dict(const Series& hs, int nu) {
  const int r = mcbf::input_order(hs);
  if (r < 1)
    throw py::value_error(r == 0 ? "the barrier depends on the input directly (relative degree 0)"
                                 : "no input appears up to order " + std::to_string(kOrder) + " at this state");
  const auto d = mcbf::barrier_derivatives<kOrder>(hs, r);
  py::dict out;
  out["degree"] = r;
  out["derivatives"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(d.h, r + 1));
  out["lg_lf"] = Eigen::VectorXd(d.lg_lf.transpose());
  out["leak"] = d.leak;
  (void)nu;
  return out;
}

template <class Model>
void bind_model_barriers(py::module_& m) {
  constexpr int nx = Model::kNx;
  using Flow = mcbf::FlowSeries<Model, kOrder>;
  m.def(
      "point_barrier_derivatives",
      [](const Model& model, py::handle x, const Obstacle& o, Body body, double offset, double clearance) {
        if (!o.is_valid()) throw py::value_error("obstacle: expected finite values and radius > 0");
        if (!std::isfinite(offset)) throw py::value_error("offset = " + num(offset) + ": expected a finite number");
        if (!(std::isfinite(clearance) && clearance >= 0))
          throw py::value_error("clearance = " + num(clearance) + ": expected a finite number >= 0");
        typename Flow::State xs;
        mcbf::propagate_flow<kOrder>(model, mcbf::bindings::vector_arg<nx>(x, "x"), xs);
        const auto hs =
            mcbf::obstacle_barrier(model.template body_point<typename Flow::Series>(xs, body, offset), o, clearance);
        return derivatives_dict(hs, Model::kNu);
      },
      py::arg("model"), py::arg("x"), py::arg("obstacle"), py::arg("body"), py::arg("offset") = 0.0,
      py::arg("clearance") = 0.0,
      "h = |p - o|^2 - (clearance + radius)^2 for a body point and a (moving) obstacle, differentiated by the\n"
      "Taylor/dual AD: dict(degree=r found by AD, derivatives=[h, h', ..., L_f^r h] along the drift,\n"
      "lg_lf=L_g L_f^(r-1) h (per affine input), leak=max |dh^(j)/dw| for j < r).");
  m.def(
      "state_limit_derivatives",
      [](const Model& model, py::handle x, int index, double limit, bool upper) {
        if (index < 0 || index >= nx)
          throw py::value_error("index = " + std::to_string(index) + ": expected a state index in [0, " +
                                std::to_string(nx) + ")");
        typename Flow::State xs;
        mcbf::propagate_flow<kOrder>(model, mcbf::bindings::vector_arg<nx>(x, "x"), xs);
        return derivatives_dict(mcbf::state_limit_barrier(xs[index], limit, upper), Model::kNu);
      },
      py::arg("model"), py::arg("x"), py::arg("index"), py::arg("limit"), py::arg("upper") = true,
      "h = limit - x[index] (upper) or x[index] + limit (lower), differentiated like point_barrier_derivatives.");
}

}  // namespace

MCBF_BINDING(30, barriers) {
  py::class_<Gains> g(m, "Gains",
                      "Linear gains of a barrier of relative degree r = len(values): nested class-K gains\n"
                      "m^j = dm^(j-1)/dt + k_j m^(j-1) (Gains.nested, the default and Theorem 2's form) or raw\n"
                      "coefficients of h^(r) + sum c_j h^(j) >= 0 (Gains.coefficients, paper eq. 27/28).");
  py::enum_<Gains::Form>(g, "Form")
      .value("NESTED", Gains::Form::kNested)
      .value("COEFFICIENTS", Gains::Form::kCoefficients);
  g.def_static(
       "nested", [](std::vector<double> k) { return Gains::nested(std::move(k)); }, py::arg("k"),
       "Per-level gains k_1..k_r, all > 0. Gains.nested([1, 2, 2]).polynomial == [4, 8, 5].")
      .def_static(
          "coefficients", [](std::vector<double> c) { return Gains::coefficients(std::move(c)); }, py::arg("c"),
          "Coefficients c_0..c_(r-1). theorem_backed is False unless s^r + sum c_j s^j has real negative roots.")
      .def_property_readonly("form", &Gains::form)
      .def_property_readonly("degree", &Gains::degree)
      .def_property_readonly("values", &Gains::values, "The numbers as given.")
      .def_property_readonly(
          "polynomial", [](const Gains& x) { return x.coefficients(); },
          "c_0..c_(r-1) of the monic characteristic polynomial s^r + sum c_j s^j.")
      .def_property_readonly("roots", &Gains::roots)
      .def_property_readonly("theorem_backed", &Gains::theorem_backed, "All roots real and negative.")
      .def_property_readonly("level_gains", &Gains::level_gains, "k_1..k_r of the level sets (empty if undefined).")
      .def("describe", &Gains::describe)
      .def("__repr__", [](const Gains& x) {
        std::string s = x.form() == Gains::Form::kNested ? "Gains.nested([" : "Gains.coefficients([";
        for (std::size_t i = 0; i < x.values().size(); ++i) s += (i ? ", " : "") + num(x.values()[i]);
        return s + "])";
      });

  const PointBarrierSpec pd{};
  py::class_<PointBarrierSpec>(m, "PointBarrier",
                               "A point on a body kept away from every obstacle: h = |p - o|^2 - (clearance + r)^2.")
      .def(py::init([](Body body, double offset, double clearance, const Gains& gains, int declared_degree,
                       double speed_weight) {
             return PointBarrierSpec{body, offset, clearance, gains, declared_degree, speed_weight};
           }),
           py::arg("body"), py::arg("offset") = pd.offset, py::arg("clearance") = pd.clearance,
           py::arg("gains") = pd.gains, py::arg("declared_degree") = 0, py::arg("speed_weight") = 0.0,
           "offset [m] along the body's axis from its reference point; clearance rho [m]; declared_degree 0 = found by "
           "AD; "
           "speed_weight gamma [s^2]: the barrier is h - gamma v^2.")
      .def_readwrite("body", &PointBarrierSpec::body)
      .def_readwrite("offset", &PointBarrierSpec::offset)
      .def_readwrite("clearance", &PointBarrierSpec::clearance)
      .def_readwrite("gains", &PointBarrierSpec::gains)
      .def_readwrite("declared_degree", &PointBarrierSpec::declared_degree)
      .def_readwrite("speed_weight", &PointBarrierSpec::speed_weight)
      .def("__repr__", [](const PointBarrierSpec& s) {
        return std::string("PointBarrier(body=") + mcbf::body_name(s.body) + ", offset=" + num(s.offset) +
               ", clearance=" + num(s.clearance) + ", gains=" + s.gains.describe() + ")";
      });

  const StateLimitSpec sd{};
  py::class_<StateLimitSpec>(m, "StateLimit", "|x[index]| <= limit as two one-sided barriers (upper, lower).")
      .def(py::init([](int index, double limit, const Gains& gains, int declared_degree) {
             return StateLimitSpec{index, limit, gains, declared_degree};
           }),
           py::arg("index"), py::arg("limit") = sd.limit, py::arg("gains") = sd.gains, py::arg("declared_degree") = 0,
           "limit NaN (default): the model's state_max()[index].")
      .def_readwrite("index", &StateLimitSpec::index)
      .def_readwrite("limit", &StateLimitSpec::limit)
      .def_readwrite("gains", &StateLimitSpec::gains)
      .def_readwrite("declared_degree", &StateLimitSpec::declared_degree)
      .def("__repr__", [](const StateLimitSpec& s) {
        return "StateLimit(index=" + std::to_string(s.index) + ", limit=" + num(s.limit) +
               ", gains=" + s.gains.describe() + ")";
      });

  bind_model_barriers<mcbf::Msttr>(m);
  bind_model_barriers<mcbf::Ssttr>(m);
}
