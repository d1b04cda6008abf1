// Python bindings of the vehicle models (msttr.hpp, ssttr.hpp) and their parts (body.hpp):
// Body, Pose2, Footprint, limits, params, and the Msttr / Ssttr classes. numpy in, numpy out;
// shapes and finiteness are checked at the boundary (convert.hpp), parameters at construction.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <sstream>
#include <string>

#include "convert.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::Body;
using mcbf::Footprint;
using mcbf::Msttr;
using mcbf::MsttrLimits;
using mcbf::MsttrParams;
using mcbf::Pose2;
using mcbf::Ssttr;
using mcbf::SsttrLimits;
using mcbf::SsttrParams;

// Shortest round-trip text of a double, as Python prints it.
std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

std::string repr(const Footprint& f) {
  return "Footprint(ahead=" + num(f.ahead) + ", behind=" + num(f.behind) + ", width=" + num(f.width) + ")";
}
std::string repr(const MsttrLimits& l) {
  return "MsttrLimits(v_max=" + num(l.v_max) + ", a_max=" + num(l.a_max) + ", psi_max=" + num(l.psi_max) +
         ", delta1_max=" + num(l.delta1_max) + ", delta2_max=" + num(l.delta2_max) + ", jerk_max=" + num(l.jerk_max) +
         ", omega1_max=" + num(l.omega1_max) + ", omega2_max=" + num(l.omega2_max) + ")";
}
std::string repr(const SsttrLimits& l) {
  return "SsttrLimits(v_max=" + num(l.v_max) + ", a_max=" + num(l.a_max) + ", psi_max=" + num(l.psi_max) +
         ", delta1_max=" + num(l.delta1_max) + ", omega1_max=" + num(l.omega1_max) + ")";
}
template <class P>
std::string repr_params(const char* name, const P& p) {
  return std::string(name) + "(l1=" + num(p.l1) + ", l2=" + num(p.l2) + ", limits=" + repr(p.limits) +
         ", tractor=" + repr(p.tractor) + ", trailer=" + repr(p.trailer) + ")";
}

// What both models share: construction from params, the affine form, Jacobians, limits, poses.
template <class Model, class Params>
void bind_model(py::module_& m, const char* name, const char* doc) {
  constexpr int nx = Model::kNx, nu = Model::kNu;
  using State = typename Model::State;
  using Input = typename Model::Input;
  py::class_<Model> c(m, name, doc);
  c.def(py::init<const Params&>(), py::arg("params") = Params{},
        "Raises ValueError naming the parameter when one is invalid.");
  c.def_property_readonly(
      "params", [](const Model& md) { return md.params(); }, "A copy of the parameters.");
  c.attr("nx") = nx;
  c.attr("nu") = nu;
  c.attr("name") = Model::kName;
  py::tuple state_names(nx), input_names(nu);
  py::dict state_index, input_index;
  for (int i = 0; i < nx; ++i) {
    state_names[i] = Model::state_name(i);
    state_index[Model::state_name(i)] = i;
  }
  for (int i = 0; i < nu; ++i) {
    input_names[i] = Model::input_name(i);
    input_index[Model::input_name(i)] = i;
  }
  c.attr("state_names") = state_names;
  c.attr("input_names") = input_names;
  c.attr("state_index") = state_index;
  c.attr("input_index") = input_index;

  c.def(
      "drift",
      [](const Model& md, py::handle x) -> State {
        return md.template drift<double>(mcbf::bindings::vector_arg<nx>(x, "x"));
      },
      py::arg("x"), "f(x) of the input-affine form, shape (nx,).");
  c.def(
      "input_matrix",
      [](const Model& md, py::handle x) ->
      typename Model::InputMatrix { return md.template input_matrix<double>(mcbf::bindings::vector_arg<nx>(x, "x")); },
      py::arg("x"), "G(x) of the input-affine form (for the affine input w), shape (nx, nu).");
  c.def(
      "dynamics",
      [](const Model& md, py::handle x, py::handle u) -> State {
        const State xv = mcbf::bindings::vector_arg<nx>(x, "x");
        const Input uv = mcbf::bindings::vector_arg<nu>(u, "u");
        return md.template dynamics<double>(xv, uv);
      },
      py::arg("x"), py::arg("u"), "F(x, u) for the physical input u, shape (nx,).");
  c.def(
      "jacobians",
      [](const Model& md, py::handle x, py::handle u) {
        typename Model::StateMatrix dfdx;
        typename Model::InputMatrix dfdu;
        md.jacobians(mcbf::bindings::vector_arg<nx>(x, "x"), mcbf::bindings::vector_arg<nu>(u, "u"), dfdx, dfdu);
        return py::make_tuple(dfdx, dfdu);
      },
      py::arg("x"), py::arg("u"), "(dF/dx, dF/du) at (x, u), shapes (nx, nx) and (nx, nu).");
  c.def(
      "affine_input",
      [](const Model& md, py::handle u) -> Input { return md.affine_input(mcbf::bindings::vector_arg<nu>(u, "u")); },
      py::arg("u"), "The affine input w = phi(u).");
  c.def(
      "physical_input",
      [](const Model& md, py::handle w) -> Input { return md.physical_input(mcbf::bindings::vector_arg<nu>(w, "w")); },
      py::arg("w"), "The physical input u = phi^-1(w).");
  c.def(
      "state_max", [](const Model& md) -> State { return md.state_max(); },
      "|x_i| <= state_max()[i] (inf: unbounded).");
  c.def(
      "input_max", [](const Model& md) -> Input { return md.input_max(); }, "|u_i| <= input_max()[i].");
  c.def(
      "affine_input_max", [](const Model& md) -> Input { return md.affine_input_max(); },
      "|w_i| <= affine_input_max()[i].");
  c.def(
      "pose",
      [](const Model& md, py::handle x, Body body) {
        return md.template pose<double>(mcbf::bindings::vector_arg<nx>(x, "x"), body);
      },
      py::arg("x"), py::arg("body"), "Pose2 of the body's reference point (midpoint of its rear axle).");
  c.def(
      "body_point",
      [](const Model& md, py::handle x, Body body, double offset) {
        if (!std::isfinite(offset)) throw py::value_error("offset = " + num(offset) + ": expected a finite number");
        const auto p = md.template body_point<double>(mcbf::bindings::vector_arg<nx>(x, "x"), body, offset);
        return Eigen::Vector2d(p.x, p.y);
      },
      py::arg("x"), py::arg("body"), py::arg("offset") = 0.0,
      "[x, y] of the point `offset` metres ahead of the body's reference point, shape (2,).");
  c.def(
      "footprint", [](const Model& md, Body body) { return md.footprint(body); }, py::arg("body"),
      "A copy of the body's footprint rectangle.");
  c.def("__repr__", [name](const Model& md) {
    return std::string(name) + "(" + repr_params((std::string(name) + "Params").c_str(), md.params()) + ")";
  });
  c.def(py::pickle([](const Model& md) { return py::make_tuple(md.params()); },
                   [](py::tuple t) { return Model(t[0].cast<Params>()); }));
}

}  // namespace

MCBF_BINDING(10, models) {
  py::enum_<Body>(m, "Body", "A body of the tractor-trailer.")
      .value("TRACTOR", Body::kTractor)
      .value("TRAILER", Body::kTrailer);

  py::class_<Pose2<double>>(m, "Pose2", "Planar pose: position [m] and heading [rad].")
      .def(py::init([](double x, double y, double heading) {
             return Pose2<double>{x, y, heading};
           }),
           py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("heading") = 0.0)
      .def_readwrite("x", &Pose2<double>::x)
      .def_readwrite("y", &Pose2<double>::y)
      .def_readwrite("heading", &Pose2<double>::heading)
      .def(
          "to_array", [](const Pose2<double>& p) { return Eigen::Vector3d(p.x, p.y, p.heading); }, "[x, y, heading]")
      .def("__repr__",
           [](const Pose2<double>& p) {
             return "Pose2(x=" + num(p.x) + ", y=" + num(p.y) + ", heading=" + num(p.heading) + ")";
           })
      .def(py::pickle([](const Pose2<double>& p) { return py::make_tuple(p.x, p.y, p.heading); },
                      [](py::tuple t) {
                        return Pose2<double>{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()};
                      }));

  const Footprint fd{};
  py::class_<Footprint>(m, "Footprint", "A body's rectangle about its reference point, aligned with its axis [m].")
      .def(py::init([](double ahead, double behind, double width) {
             Footprint f{ahead, behind, width};
             f.validate("footprint");
             return f;
           }),
           py::arg("ahead") = fd.ahead, py::arg("behind") = fd.behind, py::arg("width") = fd.width,
           "Raises ValueError naming the field when the rectangle is degenerate.")
      .def_readwrite("ahead", &Footprint::ahead)
      .def_readwrite("behind", &Footprint::behind)
      .def_readwrite("width", &Footprint::width)
      .def("__repr__", [](const Footprint& f) { return repr(f); })
      .def(py::pickle([](const Footprint& f) { return py::make_tuple(f.ahead, f.behind, f.width); },
                      [](py::tuple t) {
                        return Footprint{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()};
                      }));
  m.def("default_tractor_footprint", &mcbf::default_tractor_footprint);
  m.def("default_trailer_footprint", &mcbf::default_trailer_footprint);

  const MsttrLimits ml{};
  py::class_<MsttrLimits>(m, "MsttrLimits", "Magnitude limits of the MSTTR (paper Table 1); all > 0.")
      .def(py::init([](double v_max, double a_max, double psi_max, double delta1_max, double delta2_max,
                       double jerk_max, double omega1_max, double omega2_max) {
             MsttrParams p;
             p.limits = MsttrLimits{v_max, a_max, psi_max, delta1_max, delta2_max, jerk_max, omega1_max, omega2_max};
             Msttr::validate(p);
             return p.limits;
           }),
           py::arg("v_max") = ml.v_max, py::arg("a_max") = ml.a_max, py::arg("psi_max") = ml.psi_max,
           py::arg("delta1_max") = ml.delta1_max, py::arg("delta2_max") = ml.delta2_max,
           py::arg("jerk_max") = ml.jerk_max, py::arg("omega1_max") = ml.omega1_max,
           py::arg("omega2_max") = ml.omega2_max)
      .def_readwrite("v_max", &MsttrLimits::v_max)
      .def_readwrite("a_max", &MsttrLimits::a_max)
      .def_readwrite("psi_max", &MsttrLimits::psi_max)
      .def_readwrite("delta1_max", &MsttrLimits::delta1_max)
      .def_readwrite("delta2_max", &MsttrLimits::delta2_max)
      .def_readwrite("jerk_max", &MsttrLimits::jerk_max)
      .def_readwrite("omega1_max", &MsttrLimits::omega1_max)
      .def_readwrite("omega2_max", &MsttrLimits::omega2_max)
      .def("__repr__", [](const MsttrLimits& l) { return repr(l); })
      .def(py::pickle(
          [](const MsttrLimits& l) {
            return py::make_tuple(l.v_max, l.a_max, l.psi_max, l.delta1_max, l.delta2_max, l.jerk_max, l.omega1_max,
                                  l.omega2_max);
          },
          [](py::tuple t) {
            return MsttrLimits{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(), t[3].cast<double>(),
                               t[4].cast<double>(), t[5].cast<double>(), t[6].cast<double>(), t[7].cast<double>()};
          }));

  const SsttrLimits sl{};
  py::class_<SsttrLimits>(m, "SsttrLimits", "Magnitude limits of the SSTTR; all > 0.")
      .def(py::init([](double v_max, double a_max, double psi_max, double delta1_max, double omega1_max) {
             SsttrParams p;
             p.limits = SsttrLimits{v_max, a_max, psi_max, delta1_max, omega1_max};
             Ssttr::validate(p);
             return p.limits;
           }),
           py::arg("v_max") = sl.v_max, py::arg("a_max") = sl.a_max, py::arg("psi_max") = sl.psi_max,
           py::arg("delta1_max") = sl.delta1_max, py::arg("omega1_max") = sl.omega1_max)
      .def_readwrite("v_max", &SsttrLimits::v_max)
      .def_readwrite("a_max", &SsttrLimits::a_max)
      .def_readwrite("psi_max", &SsttrLimits::psi_max)
      .def_readwrite("delta1_max", &SsttrLimits::delta1_max)
      .def_readwrite("omega1_max", &SsttrLimits::omega1_max)
      .def("__repr__", [](const SsttrLimits& l) { return repr(l); })
      .def(py::pickle(
          [](const SsttrLimits& l) { return py::make_tuple(l.v_max, l.a_max, l.psi_max, l.delta1_max, l.omega1_max); },
          [](py::tuple t) {
            return SsttrLimits{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(), t[3].cast<double>(),
                               t[4].cast<double>()};
          }));

  const MsttrParams mp{};
  py::class_<MsttrParams>(m, "MsttrParams", "Geometry [m] and limits of an MSTTR; defaults are the paper's.")
      .def(py::init(
               [](double l1, double l2, const MsttrLimits& limits, const Footprint& tractor, const Footprint& trailer) {
                 MsttrParams p{l1, l2, limits, tractor, trailer};
                 Msttr::validate(p);
                 return p;
               }),
           py::arg("l1") = mp.l1, py::arg("l2") = mp.l2, py::arg("limits") = mp.limits, py::arg("tractor") = mp.tractor,
           py::arg("trailer") = mp.trailer, "Raises ValueError naming the key when a value is invalid.")
      .def_readwrite("l1", &MsttrParams::l1)
      .def_readwrite("l2", &MsttrParams::l2)
      .def_readwrite("limits", &MsttrParams::limits)
      .def_readwrite("tractor", &MsttrParams::tractor)
      .def_readwrite("trailer", &MsttrParams::trailer)
      .def(
          "validate", [](const MsttrParams& p) { Msttr::validate(p); },
          "Raises ValueError naming the first invalid key.")
      .def("__repr__", [](const MsttrParams& p) { return repr_params("MsttrParams", p); })
      .def(py::pickle([](const MsttrParams& p) { return py::make_tuple(p.l1, p.l2, p.limits, p.tractor, p.trailer); },
                      [](py::tuple t) {
                        return MsttrParams{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<MsttrLimits>(),
                                           t[3].cast<Footprint>(), t[4].cast<Footprint>()};
                      }));

  const SsttrParams sp{};
  py::class_<SsttrParams>(m, "SsttrParams", "Geometry [m] and limits of an SSTTR; defaults are the paper's.")
      .def(py::init(
               [](double l1, double l2, const SsttrLimits& limits, const Footprint& tractor, const Footprint& trailer) {
                 SsttrParams p{l1, l2, limits, tractor, trailer};
                 Ssttr::validate(p);
                 return p;
               }),
           py::arg("l1") = sp.l1, py::arg("l2") = sp.l2, py::arg("limits") = sp.limits, py::arg("tractor") = sp.tractor,
           py::arg("trailer") = sp.trailer, "Raises ValueError naming the key when a value is invalid.")
      .def_readwrite("l1", &SsttrParams::l1)
      .def_readwrite("l2", &SsttrParams::l2)
      .def_readwrite("limits", &SsttrParams::limits)
      .def_readwrite("tractor", &SsttrParams::tractor)
      .def_readwrite("trailer", &SsttrParams::trailer)
      .def(
          "validate", [](const SsttrParams& p) { Ssttr::validate(p); },
          "Raises ValueError naming the first invalid key.")
      .def("__repr__", [](const SsttrParams& p) { return repr_params("SsttrParams", p); })
      .def(py::pickle([](const SsttrParams& p) { return py::make_tuple(p.l1, p.l2, p.limits, p.tractor, p.trailer); },
                      [](py::tuple t) {
                        return SsttrParams{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<SsttrLimits>(),
                                           t[3].cast<Footprint>(), t[4].cast<Footprint>()};
                      }));

  bind_model<Msttr, MsttrParams>(
      m, "Msttr",
      "Multi-steering tractor-trailer, paper eq. (23)-(24): x = [x1, y1, v, a, theta, psi, delta1, delta2], "
      "u = [jerk, omega1, omega2]; the affine input is u itself.");
  bind_model<Ssttr, SsttrParams>(
      m, "Ssttr",
      "Single-steering tractor-trailer (the MSTTR with delta2 = 0): x = [x1, y1, v, theta, psi], physical input "
      "u = [accel, delta1], affine input w = [accel, tan delta1].");

  // Named indices, as in C++ (Msttr.THETA == mcbf::Msttr::kTheta).
  py::object msttr = m.attr("Msttr"), ssttr = m.attr("Ssttr");
  msttr.attr("X1") = int(Msttr::kX1);
  msttr.attr("Y1") = int(Msttr::kY1);
  msttr.attr("V") = int(Msttr::kV);
  msttr.attr("A") = int(Msttr::kA);
  msttr.attr("THETA") = int(Msttr::kTheta);
  msttr.attr("PSI") = int(Msttr::kPsi);
  msttr.attr("DELTA1") = int(Msttr::kDelta1);
  msttr.attr("DELTA2") = int(Msttr::kDelta2);
  msttr.attr("JERK") = int(Msttr::kJerk);
  msttr.attr("OMEGA1") = int(Msttr::kOmega1);
  msttr.attr("OMEGA2") = int(Msttr::kOmega2);
  ssttr.attr("X1") = int(Ssttr::kX1);
  ssttr.attr("Y1") = int(Ssttr::kY1);
  ssttr.attr("V") = int(Ssttr::kV);
  ssttr.attr("THETA") = int(Ssttr::kTheta);
  ssttr.attr("PSI") = int(Ssttr::kPsi);
  ssttr.attr("ACCEL") = int(Ssttr::kAccel);
  ssttr.attr("DELTA1") = int(Ssttr::kDelta1);  // an input of the SSTTR
  ssttr.attr("TAN_DELTA1") = int(Ssttr::kTanDelta1);
}
