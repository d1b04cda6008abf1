// Python bindings of linearize.hpp: the discrete LTV model (A, B, c) about a reference point.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <string>

#include "convert.hpp"
#include "mcbf/model/linearize.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

template <class Model>
void bind_for(py::module_& m, const char* class_name) {
  constexpr int nx = Model::kNx, nu = Model::kNu;
  using Ltv = mcbf::DiscreteLtv<Model>;
  py::class_<Ltv>(m, class_name, "x_next = A x + B u + c (unpacks as A, B, c).")
      .def_property_readonly(
          "A", [](const Ltv& l) -> typename Model::StateMatrix { return l.A; }, "shape (nx, nx)")
      .def_property_readonly(
          "B", [](const Ltv& l) -> typename Model::InputMatrix { return l.B; }, "shape (nx, nu)")
      .def_property_readonly(
          "c", [](const Ltv& l) -> typename Model::State { return l.c; }, "shape (nx,)")
      .def(
          "predict",
          [](const Ltv& l, py::handle x, py::handle u) -> typename Model::State {
            return l.predict(mcbf::bindings::vector_arg<nx>(x, "x"), mcbf::bindings::vector_arg<nu>(u, "u"));
          },
          py::arg("x"), py::arg("u"), "A x + B u + c")
      .def("__iter__",
           [](const Ltv& l) {
             return py::iter(py::make_tuple(typename Model::StateMatrix(l.A), typename Model::InputMatrix(l.B),
                                            typename Model::State(l.c)));
           })
      .def("__repr__", [class_name](const Ltv&) { return std::string("<") + class_name + " A, B, c>"; });
  m.def(
      "linearize",
      [](const Model& md, py::handle x_r, py::handle u_r, double ts) {
        const typename Model::State x = mcbf::bindings::vector_arg<nx>(x_r, "x_r");
        const typename Model::Input u = mcbf::bindings::vector_arg<nu>(u_r, "u_r");
        if (!(std::isfinite(ts) && ts > 0.0))
          throw py::value_error("ts = " + num(ts) + ": expected a finite number > 0");
        Ltv out;
        const mcbf::LinearizeStatus s = mcbf::linearize(md, x, u, ts, out);
        if (s != mcbf::LinearizeStatus::kOk) throw py::value_error(std::string("linearize: ") + mcbf::to_string(s));
        return out;
      },
      py::arg("model"), py::arg("x_r"), py::arg("u_r"), py::arg("ts"),
      "The discrete LTV model of paper eq. (26_3) about (x_r, u_r) with sample time ts: A = I + dF/dx ts, "
      "B = dF/du ts, c = (F - dF/dx x_r - dF/du u_r) ts.");
}

}  // namespace

MCBF_BINDING(13, linearize) {
  py::enum_<mcbf::LinearizeStatus>(m, "LinearizeStatus", "Outcome of a checked linearisation in C++.")
      .value("OK", mcbf::LinearizeStatus::kOk)
      .value("NON_FINITE_STATE", mcbf::LinearizeStatus::kNonFiniteState)
      .value("NON_FINITE_INPUT", mcbf::LinearizeStatus::kNonFiniteInput)
      .value("INVALID_SAMPLE_TIME", mcbf::LinearizeStatus::kInvalidSampleTime)
      .value("NON_FINITE_RESULT", mcbf::LinearizeStatus::kNonFiniteResult);
  bind_for<mcbf::Msttr>(m, "MsttrDiscreteLtv");
  bind_for<mcbf::Ssttr>(m, "SsttrDiscreteLtv");
}
