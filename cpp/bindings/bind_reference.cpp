// Python bindings of the reference planner (reference.hpp): `Reference(model, start, segments, ...)`
// returns a ReferenceMsttr or ReferenceSsttr, whose sample(t) gives (x_r, u_r).

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "convert.hpp"
#include "mcbf/tracking/reference.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::PathSegment;
using mcbf::ReferenceConfig;

// A segment from a dict with the scenario file's keys: {"line": L} or {"arc_radius": R, "turn_deg": a}
// ("turn" in radians is accepted instead of turn_deg). An unknown key is an error, not ignored.
PathSegment segment_from(const py::handle& obj, int index) {
  const std::string where = "segments[" + std::to_string(index) + "]";
  if (py::isinstance<PathSegment>(obj)) return obj.cast<PathSegment>();
  if (!py::isinstance<py::dict>(obj))
    throw py::value_error(where + ": expected a dict like {'line': 30.0} or {'arc_radius': 15.0, 'turn_deg': 90.0}");
  PathSegment s;
  bool has_turn = false;
  for (auto item : obj.cast<py::dict>()) {
    const std::string key = py::str(item.first);
    const double value = item.second.cast<double>();
    if (key == "line") {
      s.line = value;
    } else if (key == "arc_radius") {
      s.arc_radius = value;
    } else if (key == "turn_deg" || key == "turn") {
      if (has_turn) throw py::value_error(where + ": give either turn_deg or turn (radians), not both");
      has_turn = true;
      s.turn = key == "turn" ? value : value * M_PI / 180.0;
    } else {
      throw py::value_error(where + "." + key + ": unknown key (expected line, arc_radius, turn_deg or turn)");
    }
  }
  return s;
}

template <class Model>
void bind_reference(py::module_& m, const char* name) {
  using Ref = mcbf::Reference<Model>;
  constexpr int nx = Model::kNx, nu = Model::kNu;
  using RowStates = Eigen::Matrix<double, Eigen::Dynamic, nx, Eigen::RowMajor>;
  using RowInputs = Eigen::Matrix<double, Eigen::Dynamic, nu, Eigen::RowMajor>;
  py::class_<Ref> c(m, name,
                    "A planned reference trajectory: the model integrated under a piecewise-constant input "
                    "(see reference.hpp). Built by mcbf.Reference(model, ...).");
  c.def(
      "sample",
      [](const Ref& r, double t) {
        typename Model::State x;
        typename Model::Input u;
        r.sample(t, x, u);
        return py::make_tuple(x, u);
      },
      py::arg("t"), "(x_r(t), u_r(t)); the start before t = 0, the held final pose after the end.");
  c.def("state", &Ref::state, py::arg("t"), "x_r(t), shape (nx,).");
  c.def("input", &Ref::input, py::arg("t"), "u_r(t), shape (nu,).");
  c.def_property_readonly("duration", &Ref::duration, "time at which the reference comes to rest [s]");
  c.def_property_readonly("grid_step", &Ref::grid_step, "cell of the piecewise-constant input [s]");
  c.def_property_readonly("num_cells", &Ref::num_cells);
  c.def_property_readonly(
      "grid_times",
      [](const Ref& r) {
        Eigen::VectorXd t(r.num_cells() + 1);
        for (int i = 0; i <= r.num_cells(); ++i) t[i] = i * r.grid_step();
        return t;
      },
      "t_i = i * grid_step, shape (num_cells + 1,)");
  c.def_property_readonly(
      "grid_states",
      [](const Ref& r) {
        RowStates a(r.num_cells() + 1, static_cast<int>(Model::kNx));
        for (int i = 0; i <= r.num_cells(); ++i) a.row(i) = r.grid_states()[i].transpose();
        return a;
      },
      "x_r(t_i), shape (num_cells + 1, nx)");
  c.def_property_readonly(
      "grid_inputs",
      [](const Ref& r) {
        RowInputs a(r.num_cells(), static_cast<int>(Model::kNu));
        for (int i = 0; i < r.num_cells(); ++i) a.row(i) = r.grid_inputs()[i].transpose();
        return a;
      },
      "u_r over cell i (held on [t_i, t_i+1)), shape (num_cells, nu)");
  c.def_property_readonly(
      "grid_distance",
      [](const Ref& r) {
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(r.grid_distance().data(), r.grid_distance().size()));
      },
      "planned distance along the path at t_i [m]");
  c.def_property_readonly(
      "path_length", [](const Ref& r) { return r.path().length(); }, "[m]");
  c.def(
      "path_curvature", [](const Ref& r, double s) { return r.path().curvature(s); }, py::arg("s"),
      "curvature of the planned path at arc length s [1/m]");
  c.def(
      "path_heading", [](const Ref& r, double s) { return r.path().heading(s); }, py::arg("s"),
      "heading of the planned path at arc length s [rad]");
  c.def_property_readonly(
      "transition_lengths",
      [](const Ref& r) {
        std::vector<double> t;
        for (int i = 0; i + 1 < r.path().num_segments(); ++i) t.push_back(r.path().transition_length(i));
        return t;
      },
      "clothoid length between segment i and i+1 [m]");
  c.def_property_readonly("model", &Ref::model);
}

template <class Model>
mcbf::Reference<Model> make(const Model& model, py::handle start, py::handle segments, double speed,
                            double initial_speed, double transition_length, bool stop_at_end, double run_out_time,
                            double grid_step, int substeps, double steering_rate_fraction, double accel_fraction,
                            double jerk_fraction) {
  ReferenceConfig c;
  const Eigen::Vector3d s = mcbf::bindings::vector_arg<3>(start, "start");
  c.start = mcbf::Pose2<double>{s[0], s[1], s[2]};
  int i = 0;
  for (auto seg : segments) c.segments.push_back(segment_from(seg, i++));
  c.speed = speed;
  c.initial_speed = initial_speed;
  c.transition_length = transition_length;
  c.stop_at_end = stop_at_end;
  c.run_out_time = run_out_time;
  c.grid_step = grid_step;
  c.substeps = substeps;
  c.steering_rate_fraction = steering_rate_fraction;
  c.accel_fraction = accel_fraction;
  c.jerk_fraction = jerk_fraction;
  return mcbf::Reference<Model>(model, c);  // std::invalid_argument → ValueError naming the key
}

template <class Model>
void def_factory(py::module_& m) {
  m.def("Reference", &make<Model>, py::arg("model"), py::arg("start"), py::arg("segments"), py::arg("speed") = 4.0,
        py::arg("initial_speed") = 4.0, py::arg("transition_length") = 0.0, py::arg("stop_at_end") = true,
        py::arg("run_out_time") = 20.0, py::arg("grid_step") = 0.01, py::arg("substeps") = 2,
        py::arg("steering_rate_fraction") = 0.5, py::arg("accel_fraction") = 0.5, py::arg("jerk_fraction") = 0.5,
        "Plans a reference for `model` (Msttr or Ssttr): start = [x, y, heading], segments = "
        "[{'line': 30}, {'arc_radius': 15, 'turn_deg': 90}, ...]. Raises ValueError naming the key.");
}

}  // namespace

MCBF_BINDING(48, reference) {  // before the MPC, whose step() takes a Reference
  py::class_<PathSegment>(m, "PathSegment", "A line (line > 0) or an arc (arc_radius > 0, turn [rad], + = left).")
      .def(py::init([](double line, double arc_radius, double turn) {
             return PathSegment{line, arc_radius, turn};
           }),
           py::arg("line") = 0.0, py::arg("arc_radius") = 0.0, py::arg("turn") = 0.0)
      .def_readwrite("line", &PathSegment::line)
      .def_readwrite("arc_radius", &PathSegment::arc_radius)
      .def_readwrite("turn", &PathSegment::turn)
      .def_property_readonly("length", &PathSegment::length)
      .def_property_readonly("curvature", &PathSegment::curvature);
  bind_reference<mcbf::Msttr>(m, "ReferenceMsttr");
  bind_reference<mcbf::Ssttr>(m, "ReferenceSsttr");
  def_factory<mcbf::Msttr>(m);
  def_factory<mcbf::Ssttr>(m);
}
