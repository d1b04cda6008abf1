// Python bindings of obstacle.hpp (Obstacle of every shape, shared by later bindings) and geometry.hpp:
// signed distances between footprints and obstacles, corners, clearances. Arguments are validated
// here, so a NaN or a degenerate shape is a ValueError naming it instead of a NaN result.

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
  try {
    o.validate(where);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

/// (n, 2) points [x, y] from a Python sequence or array, named `where` in errors.
std::vector<mcbf::Point2<double>> points_arg(py::handle points, const char* where) {
  std::vector<mcbf::Point2<double>> out;
  for (py::handle p : py::iter(points)) {
    const Eigen::Vector2d v = mcbf::bindings::vector_arg<2>(p, where);
    out.push_back({v[0], v[1]});
  }
  return out;
}

template <class F>
Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> vertex_array(const Obstacle& o, F&& at) {
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> a(o.num_vertices, 2);
  for (int i = 0; i < o.num_vertices; ++i) {
    const mcbf::Point2<double> v = at(i);
    a.row(i) << v.x, v.y;
  }
  return a;
}

/// A setter of one number of the obstacle that keeps it valid (ValueError naming the field otherwise).
template <double Obstacle::*Field>
void set_checked(Obstacle& o, double v) {
  Obstacle changed = o;
  changed.*Field = v;
  check_obstacle(changed, "obstacle");
  o = changed;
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
      "Signed distance [m] between the body's footprint at state x and the obstacle (< 0: overlap).");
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
  py::class_<Obstacle>(m, "Obstacle",
                       "An obstacle: a disc, box, segment (a wall) or convex polygon, i.e. a convex core of 1 to 8 "
                       "vertices (counter-clockwise, in its own frame) grown by `radius`, posed at (x, y, heading) "
                       "when observed and moving at (vx, vy) [m/s], turning at yaw_rate [rad/s]. "
                       "Obstacle(x, y, radius, vx, vy) is a disc; Obstacle.box, .segment and .polygon make the others.")
      .def(py::init([](double x, double y, double radius, double vx, double vy) {
             const Obstacle o{x, y, radius, vx, vy};
             check_obstacle(o, "obstacle");
             return o;
           }),
           py::arg("x") = od.x, py::arg("y") = od.y, py::arg("radius") = od.radius, py::arg("vx") = od.vx,
           py::arg("vy") = od.vy, "A disc. Raises ValueError naming the field when one is not finite or radius <= 0.")
      .def_static(
          "box",
          [](double x, double y, double heading, double length, double width, double vx, double vy, double yaw_rate,
             double radius) {
            if (!(length > 0.0)) throw py::value_error("box length = " + num(length) + ": expected a number > 0");
            if (!(width > 0.0)) throw py::value_error("box width = " + num(width) + ": expected a number > 0");
            Obstacle o = Obstacle::box(x, y, heading, length, width, vx, vy, yaw_rate);
            o.radius = radius;
            check_obstacle(o, "box");
            return o;
          },
          py::arg("x"), py::arg("y"), py::arg("heading"), py::arg("length"), py::arg("width"), py::arg("vx") = 0.0,
          py::arg("vy") = 0.0, py::arg("yaw_rate") = 0.0, py::arg("radius") = 0.0,
          "A box of length × width [m] centred on (x, y), its length along heading [rad]; radius rounds it.")
      .def_static(
          "segment",
          [](double x0, double y0, double x1, double y1, double thickness, double vx, double vy) {
            Obstacle o = Obstacle::segment(x0, y0, x1, y1, thickness);
            o.vx = vx, o.vy = vy;
            check_obstacle(o, "segment");
            return o;
          },
          py::arg("x0"), py::arg("y0"), py::arg("x1"), py::arg("y1"), py::arg("thickness") = 0.0, py::arg("vx") = 0.0,
          py::arg("vy") = 0.0, "A wall from (x0, y0) to (x1, y1), thickness [m] thick (0: a line).")
      .def_static(
          "polygon",
          [](py::handle vertices, double radius, double vx, double vy, double yaw_rate) {
            const std::vector<mcbf::Point2<double>> world = points_arg(vertices, "vertices[i]");
            if (world.size() < 3 || world.size() > static_cast<std::size_t>(mcbf::kMaxShapeVertices))
              throw py::value_error("polygon vertices: " + std::to_string(world.size()) + " given, expected 3 to " +
                                    std::to_string(mcbf::kMaxShapeVertices));
            Obstacle o = Obstacle::polygon(world.data(), static_cast<int>(world.size()));
            o.radius = radius, o.vx = vx, o.vy = vy, o.yaw_rate = yaw_rate;
            check_obstacle(o, "polygon");
            return o;
          },
          py::arg("vertices"), py::arg("radius") = 0.0, py::arg("vx") = 0.0, py::arg("vy") = 0.0,
          py::arg("yaw_rate") = 0.0,
          "A convex polygon of its world vertices [[x, y], ...], counter-clockwise, posed at their mean.")
      .def_property(
          "x", [](const Obstacle& o) { return o.x; }, &set_checked<&Obstacle::x>)
      .def_property(
          "y", [](const Obstacle& o) { return o.y; }, &set_checked<&Obstacle::y>)
      .def_property(
          "radius", [](const Obstacle& o) { return o.radius; }, &set_checked<&Obstacle::radius>,
          "a disc's radius; the growth of any other shape's core (0: its polygon itself) [m]")
      .def_property(
          "vx", [](const Obstacle& o) { return o.vx; }, &set_checked<&Obstacle::vx>)
      .def_property(
          "vy", [](const Obstacle& o) { return o.vy; }, &set_checked<&Obstacle::vy>)
      .def_property(
          "heading", [](const Obstacle& o) { return o.heading; }, &set_checked<&Obstacle::heading>, "[rad]")
      .def_property(
          "yaw_rate", [](const Obstacle& o) { return o.yaw_rate; }, &set_checked<&Obstacle::yaw_rate>, "[rad/s]")
      .def_property(
          "position_error", [](const Obstacle& o) { return o.position_error; }, &set_checked<&Obstacle::position_error>,
          "its own declared bound on |centre reported - true| [m]; negative: the controller's default "
          "([safety.uncertainty] obstacle_position)")
      .def_property(
          "radius_error", [](const Obstacle& o) { return o.radius_error; }, &set_checked<&Obstacle::radius_error>,
          "its own declared bound on |radius reported - true| [m]; negative: the controller's default")
      .def_property_readonly(
          "kind", [](const Obstacle& o) { return std::string(mcbf::to_string(o.kind)); },
          "\"disc\", \"box\", \"segment\" or \"polygon\"")
      .def_property_readonly(
          "vertices", [](const Obstacle& o) { return vertex_array(o, [&](int i) { return o.vertices[i]; }); },
          "the core's vertices in the obstacle's own frame, (n, 2)")
      .def(
          "world_vertices",
          [](const Obstacle& o, double dt) { return vertex_array(o, [&](int i) { return o.vertex(i, dt); }); },
          py::arg("dt") = 0.0, "the core's vertices in the world dt seconds after it was observed, (n, 2)")
      .def("bounding_radius", &Obstacle::bounding_radius, "radius of the smallest disc about (x, y) holding it [m]")
      .def(
          "advanced",
          [](const Obstacle& o, double dt) {
            if (!std::isfinite(dt)) throw py::value_error("dt = " + num(dt) + ": expected a finite number");
            return o.advanced(dt);
          },
          py::arg("dt"), "The obstacle moved on by its velocity (and turned by its yaw rate) for dt seconds.")
      .def("is_valid", &Obstacle::is_valid)
      .def(
          "validate", [](const Obstacle& o, const std::string& where) { check_obstacle(o, where.c_str()); },
          py::arg("where") = "obstacle", "Raises ValueError naming `where` and the field when it is not valid.")
      .def(
          "distance",
          [](const Obstacle& o, py::handle point, double dt) {
            const Eigen::Vector2d p = mcbf::bindings::vector_arg<2>(point, "point");
            return mcbf::signed_distance(o, mcbf::Point2<double>{p[0], p[1]}, dt);
          },
          py::arg("point"), py::arg("dt") = 0.0,
          "Signed distance [m] from the point [x, y] to the obstacle dt seconds after it was observed (< 0: inside).")
      .def("__repr__",
           [](const Obstacle& o) {
             const std::string motion = ", vx=" + num(o.vx) + ", vy=" + num(o.vy);
             switch (o.kind) {
               case mcbf::ShapeKind::kBox:
                 return "Obstacle.box(x=" + num(o.x) + ", y=" + num(o.y) + ", heading=" + num(o.heading) +
                        ", length=" + num(2 * o.vertices[0].x) + ", width=" + num(2 * o.vertices[0].y) + motion +
                        ", yaw_rate=" + num(o.yaw_rate) + ", radius=" + num(o.radius) + ")";
               case mcbf::ShapeKind::kSegment: {
                 const mcbf::Point2<double> a = o.vertex(0), b = o.vertex(1);
                 return "Obstacle.segment(x0=" + num(a.x) + ", y0=" + num(a.y) + ", x1=" + num(b.x) +
                        ", y1=" + num(b.y) + ", thickness=" + num(2 * o.radius) + motion + ")";
               }
               case mcbf::ShapeKind::kPolygon: {
                 std::string v;
                 for (int i = 0; i < o.num_vertices; ++i) {
                   const mcbf::Point2<double> p = o.vertex(i);
                   v += (i ? ", (" : "(") + num(p.x) + ", " + num(p.y) + ")";
                 }
                 return "Obstacle.polygon([" + v + "], radius=" + num(o.radius) + motion +
                        ", yaw_rate=" + num(o.yaw_rate) + ")";
               }
               case mcbf::ShapeKind::kDisc: break;
             }
             return "Obstacle(x=" + num(o.x) + ", y=" + num(o.y) + ", radius=" + num(o.radius) + motion + ")";
           })
      .def(py::pickle(
          [](const Obstacle& o) {
            py::list vertices;
            for (int i = 0; i < o.num_vertices; ++i) vertices.append(py::make_tuple(o.vertices[i].x, o.vertices[i].y));
            return py::make_tuple(o.x, o.y, o.radius, o.vx, o.vy, static_cast<int>(o.kind), o.heading, o.yaw_rate,
                                  vertices);
          },
          [](py::tuple t) {
            Obstacle o{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(), t[3].cast<double>(),
                       t[4].cast<double>()};
            if (t.size() > 5) {
              o.kind = static_cast<mcbf::ShapeKind>(t[5].cast<int>());
              o.heading = t[6].cast<double>();
              o.yaw_rate = t[7].cast<double>();
              const std::vector<mcbf::Point2<double>> v = points_arg(t[8], "vertices[i]");
              o.num_vertices = static_cast<int>(v.size());
              for (std::size_t i = 0; i < v.size() && i < o.vertices.size(); ++i) o.vertices[i] = v[i];
            }
            check_obstacle(o, "obstacle");
            return o;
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
      "Signed distance [m] between the footprint rectangle at pose and the obstacle (as observed): > 0 apart, "
      "< 0 overlap (minus the penetration depth, the shortest translation that separates them).");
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
