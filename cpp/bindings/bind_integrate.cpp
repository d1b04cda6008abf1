// Python bindings of integrate.hpp: RK4 with the input held. Bad arguments are ValueErrors
// naming the argument (index and value for arrays); a C++ status other than ok is a ValueError
// carrying the status text.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <string>

#include "convert.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

void check_time(const char* name, double value, bool strictly_positive) {
  if (!std::isfinite(value) || value < 0.0 || (strictly_positive && value == 0.0))
    throw py::value_error(std::string(name) + " = " + num(value) + ": expected a finite number " +
                          (strictly_positive ? "> 0" : ">= 0"));
}

template <class Model>
void bind_for(py::module_& m) {
  constexpr int nx = Model::kNx, nu = Model::kNu;
  using State = typename Model::State;
  m.def(
      "rk4_step",
      [](const Model& md, py::handle x, py::handle u, double dt) -> State {
        const State xv = mcbf::bindings::vector_arg<nx>(x, "x");
        const typename Model::Input uv = mcbf::bindings::vector_arg<nu>(u, "u");
        check_time("dt", dt, false);
        State out;
        const mcbf::IntegrateStatus s = mcbf::rk4_step(md, xv, uv, dt, out);
        if (s != mcbf::IntegrateStatus::kOk) throw py::value_error(std::string("rk4_step: ") + mcbf::to_string(s));
        return out;
      },
      py::arg("model"), py::arg("x"), py::arg("u"), py::arg("dt"),
      "One RK4 step of dt seconds with the physical input u held; returns the next state.");
  m.def(
      "integrate",
      [](const Model& md, py::handle x, py::handle u, double duration, double substep, int max_substeps) -> State {
        const State xv = mcbf::bindings::vector_arg<nx>(x, "x");
        const typename Model::Input uv = mcbf::bindings::vector_arg<nu>(u, "u");
        check_time("duration", duration, false);
        check_time("substep", substep, true);
        if (max_substeps < 1)
          throw py::value_error("max_substeps = " + std::to_string(max_substeps) + ": expected >= 1");
        State out;
        const mcbf::IntegrateStatus s = mcbf::integrate(md, xv, uv, duration, substep, out, max_substeps);
        if (s != mcbf::IntegrateStatus::kOk) throw py::value_error(std::string("integrate: ") + mcbf::to_string(s));
        return out;
      },
      py::arg("model"), py::arg("x"), py::arg("u"), py::arg("duration"), py::arg("substep"),
      py::arg("max_substeps") = mcbf::kDefaultMaxSubsteps,
      "The state after `duration` seconds with u held, in RK4 steps of `substep` (the last one shortened "
      "so that the steps add up to duration exactly).");
}

}  // namespace

MCBF_BINDING(12, integrate) {
  py::enum_<mcbf::IntegrateStatus>(m, "IntegrateStatus", "Outcome of a checked integration in C++.")
      .value("OK", mcbf::IntegrateStatus::kOk)
      .value("NON_FINITE_STATE", mcbf::IntegrateStatus::kNonFiniteState)
      .value("NON_FINITE_INPUT", mcbf::IntegrateStatus::kNonFiniteInput)
      .value("INVALID_DURATION", mcbf::IntegrateStatus::kInvalidDuration)
      .value("INVALID_SUBSTEP", mcbf::IntegrateStatus::kInvalidSubstep)
      .value("TOO_MANY_SUBSTEPS", mcbf::IntegrateStatus::kTooManySubsteps)
      .value("NON_FINITE_RESULT", mcbf::IntegrateStatus::kNonFiniteResult);
  m.def("substep_count", &mcbf::substep_count, py::arg("duration"), py::arg("substep"),
        py::arg("max_substeps") = mcbf::kDefaultMaxSubsteps,
        "How many RK4 steps integrate() takes (-1: more than max_substeps).");
  bind_for<mcbf::Msttr>(m);
  bind_for<mcbf::Ssttr>(m);
}
