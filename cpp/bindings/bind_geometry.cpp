// Python bindings of obstacle.hpp (Obstacle, shared by later bindings) and geometry.hpp: signed
// distances between footprints and discs, corners, clearances. Arguments are validated here, so
// a NaN or a degenerate rectangle is a ValueError naming it instead of a NaN result.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>  // std::vector<Obstacle> from a Python sequence

#include <string>
#include <utility>
#include <vector>

#include "convert.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/model/ssttr.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::Body;
using mcbf::Footprint;
using mcbf::Obstacle;
using mcbf::Pose2;

std::string num(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

void finite(const char* where, const char* key, double value) {
  if (!std::isfinite(value))
    throw py::value_error(std::string(where) + "." + key + " = " + num(value) + ": expected a finite number");
}

void check_obstacle(const Obstacle& o, const char* where) {
  finite(where, "x", o.x);
  finite(where, "y", o.y);
  if (!(std::isfinite(o.radius) && o.radius > 0.0))
    throw py::value_error(std::string(where) + ".radius = " + num(o.radius) + ": expected a finite number > 0");
  finite(where, "vx", o.vx);
  finite(where, "vy", o.vy);
}

void check_pose(const Pose2<double>& p) {
  finite("pose", "x", p.x);
  finite("pose", "y", p.y);
  finite("pose", "heading", p.heading);
}

Eigen::Matrix<double, 4, 2, Eigen::RowMajor> corners_array(const std::array<mcbf::Point2<double>, 4>& c) {
  Eigen::Matrix<double, 4, 2, Eigen::RowMajor> a;
  for (int i = 0; i < 4; ++i) a.row(i) << c[i].x, c[i].y;
  return a;
}

template <class Model>
void bind_model_geometry(py::module_& m) {
  constexpr int nx = Model::kNx;
  m.def(
      "clearance",
      [](const Model& md, py::handle x, Body body, const Obstacle& o) {
        check_obstacle(o, "obstacle");
        return mcbf::clearance(md, mcbf::bindings::vector_arg<nx>(x, "x"), body, o);
      },
      py::arg("model"), py::arg("x"), py::arg("body"), py::arg("obstacle"),
      "Signed distance [m] between the body's footprint at state x and the obstacle disc (< 0: overlap).");
  m.def(
      "body_corners",
      [](const Model& md, py::handle x, Body body) {
        return corners_array(mcbf::body_corners(md, mcbf::bindings::vector_arg<nx>(x, "x"), body));
      },
      py::arg("model"), py::arg("x"), py::arg("body"),
      "Corners of the body's footprint at state x, shape (4, 2), counter-clockwise from front-left.");
  m.def(
      "min_clearance",
      [](const Model& md, py::handle x, const std::vector<Obstacle>& obstacles) {
        for (const Obstacle& o : obstacles) check_obstacle(o, "obstacles[i]");
        return mcbf::min_clearance(md, mcbf::bindings::vector_arg<nx>(x, "x"),
                                   mcbf::ObstacleView{obstacles.data(), static_cast<int>(obstacles.size())});
      },
      py::arg("model"), py::arg("x"), py::arg("obstacles"),
      "The closest (body, obstacle) pair at state x: MinClearance(distance, body, obstacle index).");
}

}  // namespace

MCBF_BINDING(11, geometry) {
  const Obstacle od{};
  py::class_<Obstacle>(m, "Obstacle", "A disc obstacle: centre [m] when observed, radius [m] > 0, velocity [m/s].")
      .def(py::init([](double x, double y, double radius, double vx, double vy) {
             const Obstacle o{x, y, radius, vx, vy};
             check_obstacle(o, "obstacle");
             return o;
           }),
           py::arg("x") = od.x, py::arg("y") = od.y, py::arg("radius") = od.radius, py::arg("vx") = od.vx,
           py::arg("vy") = od.vy, "Raises ValueError naming the field when one is not finite or radius <= 0.")
      .def_property(
          "x", [](const Obstacle& o) { return o.x; },
          [](Obstacle& o, double v) {
            finite("obstacle", "x", v);
            o.x = v;
          })
      .def_property(
          "y", [](const Obstacle& o) { return o.y; },
          [](Obstacle& o, double v) {
            finite("obstacle", "y", v);
            o.y = v;
          })
      .def_property(
          "radius", [](const Obstacle& o) { return o.radius; },
          [](Obstacle& o, double v) {
            if (!(std::isfinite(v) && v > 0.0))
              throw py::value_error("obstacle.radius = " + num(v) + ": expected a finite number > 0");
            o.radius = v;
          })
      .def_property(
          "vx", [](const Obstacle& o) { return o.vx; },
          [](Obstacle& o, double v) {
            finite("obstacle", "vx", v);
            o.vx = v;
          })
      .def_property(
          "vy", [](const Obstacle& o) { return o.vy; },
          [](Obstacle& o, double v) {
            finite("obstacle", "vy", v);
            o.vy = v;
          })
      .def(
          "advanced",
          [](const Obstacle& o, double dt) {
            if (!std::isfinite(dt)) throw py::value_error("dt = " + num(dt) + ": expected a finite number");
            return o.advanced(dt);
          },
          py::arg("dt"), "The obstacle with its centre moved on by its velocity for dt seconds.")
      .def("is_valid", &Obstacle::is_valid)
      .def("__repr__",
           [](const Obstacle& o) {
             return "Obstacle(x=" + num(o.x) + ", y=" + num(o.y) + ", radius=" + num(o.radius) + ", vx=" + num(o.vx) +
                    ", vy=" + num(o.vy) + ")";
           })
      .def(py::pickle([](const Obstacle& o) { return py::make_tuple(o.x, o.y, o.radius, o.vx, o.vy); },
                      [](py::tuple t) {
                        return Obstacle{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                        t[3].cast<double>(), t[4].cast<double>()};
                      }));

  py::class_<mcbf::MinClearance>(m, "MinClearance", "The closest body-obstacle pair.")
      .def_readonly("distance", &mcbf::MinClearance::distance, "signed distance [m]; inf when there are no obstacles")
      .def_readonly("body", &mcbf::MinClearance::body)
      .def_readonly("obstacle", &mcbf::MinClearance::obstacle, "index into the obstacles, -1 when there are none")
      .def("__repr__", [](const mcbf::MinClearance& c) {
        return "MinClearance(distance=" + num(c.distance) + ", body=" + mcbf::body_name(c.body) +
               ", obstacle=" + std::to_string(c.obstacle) + ")";
      });

  m.def(
      "signed_distance",
      [](const Pose2<double>& pose, const Footprint& footprint, const Obstacle& obstacle) {
        check_pose(pose);
        footprint.validate("footprint");
        check_obstacle(obstacle, "obstacle");
        return mcbf::signed_distance(pose, footprint, obstacle);
      },
      py::arg("pose"), py::arg("footprint"), py::arg("obstacle"),
      "Signed distance [m] between the footprint rectangle at pose and the disc: > 0 apart, < 0 overlap "
      "(centre inside: minus its distance to the boundary, minus the radius).");
  m.def(
      "signed_distance",
      [](const Pose2<double>& pose, const Footprint& footprint, py::handle point) {
        check_pose(pose);
        footprint.validate("footprint");
        const Eigen::Vector2d p = mcbf::bindings::vector_arg<2>(point, "point");
        return mcbf::signed_distance(pose, footprint, mcbf::Point2<double>{p[0], p[1]});
      },
      py::arg("pose"), py::arg("footprint"), py::arg("point"),
      "Signed distance [m] from a point [x, y] to the footprint rectangle at pose (< 0 inside).");
  m.def(
      "footprint_corners",
      [](const Pose2<double>& pose, const Footprint& footprint) {
        check_pose(pose);
        footprint.validate("footprint");
        return corners_array(mcbf::footprint_corners(pose, footprint));
      },
      py::arg("pose"), py::arg("footprint"),
      "Corners of the footprint rectangle at pose, shape (4, 2), counter-clockwise from front-left.");
  m.def(
      "footprint_covering",
      [](const Footprint& footprint, int n) {
        footprint.validate("footprint");
        if (n < 1 || n > mcbf::kMaxCoveringDiscs)
          throw py::value_error("n = " + std::to_string(n) + ": expected a number of discs in [1, " +
                                std::to_string(mcbf::kMaxCoveringDiscs) + "]");
        std::vector<std::pair<double, double>> out;
        for (const mcbf::AxisDisc& d : mcbf::footprint_covering(footprint, n)) out.emplace_back(d.offset, d.radius);
        return out;
      },
      py::arg("footprint"), py::arg("n"),
      "n equal discs on the body's axis that cover the footprint: [(offset ahead of the reference point, radius)].");
  m.def(
      "covering_disc_count",
      [](const Footprint& footprint, double tolerance) {
        footprint.validate("footprint");
        if (!(std::isfinite(tolerance) && tolerance > 0))
          throw py::value_error("tolerance = " + num(tolerance) + ": expected a finite number > 0");
        try {
          return mcbf::covering_disc_count(footprint, tolerance, mcbf::kMaxCoveringDiscs, "footprint");
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
      },
      py::arg("footprint"), py::arg("tolerance"),
      "The fewest equal discs whose covering radius is <= (1 + tolerance) x half the width.");
  m.def(
      "uncovered_point",
      [](const Footprint& footprint, const std::vector<std::pair<double, double>>& discs) -> py::object {
        footprint.validate("footprint");
        std::vector<mcbf::AxisDisc> d;
        d.reserve(discs.size());
        for (const auto& [offset, radius] : discs) d.push_back({offset, radius});
        const auto gap = mcbf::uncovered_point(footprint, d);
        if (!gap) return py::none();
        return py::make_tuple(gap->along, gap->across, gap->where);
      },
      py::arg("footprint"), py::arg("discs"),
      "None when the discs [(offset, radius)] on the body's axis cover the footprint (exact), else "
      "(along, across, description) of a boundary point in the body frame that no disc contains.");
  bind_model_geometry<mcbf::Msttr>(m);
  bind_model_geometry<mcbf::Ssttr>(m);
}
