#pragma once
// Obstacle shapes beyond the disc: an oriented box, a convex polygon, a segment (a wall of a given
// thickness), each a convex polygon "core" grown by a radius, so that one exact distance serves them
// all: a disc is a one-vertex core grown by its radius, a wall a two-vertex core grown by half its
// thickness, a box or a polygon a core grown by 0 (or by a rounding).
//
// The core's vertices are given counter-clockwise in the shape's own frame (x forward along its
// heading, y to the left) about its position; a moving shape translates at (vx, vy) and turns at
// yaw_rate about its position. Sign convention as in geometry.hpp: > 0 apart, < 0 overlapping.
// Nothing here allocates except validate()'s message; a NaN argument gives a NaN result.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "mcbf/model/body.hpp"
#include "mcbf/model/geometry.hpp"

namespace mcbf {

/// The most vertices of a shape's core (a box has 4).
constexpr int kMaxShapeVertices = 8;

/// How a shape was given: what it is called in messages, scenario files and figures.
enum class ShapeKind : int { kDisc = 0, kBox = 1, kPolygon = 2, kSegment = 3 };

inline const char* to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kDisc: return "disc";
    case ShapeKind::kBox: return "box";
    case ShapeKind::kPolygon: return "polygon";
    case ShapeKind::kSegment: return "segment";
  }
  return "unknown";
}

/// A convex polygon core (1 to kMaxShapeVertices vertices, counter-clockwise, in the shape's frame)
/// grown by `radius`, posed at (x, y, heading) when observed and moving at (vx, vy, yaw_rate).
struct Shape {
  ShapeKind kind = ShapeKind::kDisc;
  double x = 0.0, y = 0.0, heading = 0.0;                    ///< [m, m, rad]
  double radius = 1.0;                                       ///< growth of the core [m] (>= 0; > 0 for a disc)
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;                 ///< [m/s, m/s, rad/s]
  int num_vertices = 1;                                      ///< of the core
  std::array<Point2<double>, kMaxShapeVertices> vertices{};  ///< the core's, in the shape's frame

  /// A disc of `radius` about (x, y).
  static Shape disc(double x, double y, double radius, double vx = 0.0, double vy = 0.0) {
    Shape s;
    s.kind = ShapeKind::kDisc;
    s.x = x, s.y = y, s.radius = radius, s.vx = vx, s.vy = vy;
    return s;
  }
  /// A box of `length` × `width` centred on (x, y), its length along `heading`.
  static Shape box(double x, double y, double heading, double length, double width, double vx = 0.0, double vy = 0.0,
                   double yaw_rate = 0.0) {
    Shape s;
    s.kind = ShapeKind::kBox;
    s.x = x, s.y = y, s.heading = heading, s.radius = 0.0, s.vx = vx, s.vy = vy, s.yaw_rate = yaw_rate;
    const double a = 0.5 * length, b = 0.5 * width;
    s.num_vertices = 4;
    s.vertices[0] = {a, b};
    s.vertices[1] = {-a, b};
    s.vertices[2] = {-a, -b};
    s.vertices[3] = {a, -b};
    return s;
  }
  /// A wall from (x0, y0) to (x1, y1), `thickness` thick (0: a line that must not be crossed).
  static Shape segment(double x0, double y0, double x1, double y1, double thickness) {
    Shape s;
    s.kind = ShapeKind::kSegment;
    s.x = 0.5 * (x0 + x1), s.y = 0.5 * (y0 + y1), s.radius = 0.5 * thickness;
    s.num_vertices = 2;
    s.vertices[0] = {x0 - s.x, y0 - s.y};
    s.vertices[1] = {x1 - s.x, y1 - s.y};
    return s;
  }

  /// Vertex i of the core in the world, `dt` seconds after it was observed.
  Point2<double> vertex(int i, double dt = 0.0) const {
    const double psi = heading + yaw_rate * dt;
    const double c = std::cos(psi), s = std::sin(psi);
    const Point2<double>& v = vertices[i];
    return {x + vx * dt + c * v.x - s * v.y, y + vy * dt + s * v.x + c * v.y};
  }

  /// The world point p in the shape's own frame, `dt` seconds after it was observed.
  Point2<double> to_local(const Point2<double>& p, double dt = 0.0) const {
    const double psi = heading + yaw_rate * dt;
    const double c = std::cos(psi), s = std::sin(psi);
    const double dx = p.x - (x + vx * dt), dy = p.y - (y + vy * dt);
    return {c * dx + s * dy, -s * dx + c * dy};
  }

  /// The shape `dt` seconds after it was observed (pose advanced, velocities kept).
  Shape advanced(double dt) const {
    Shape s = *this;
    s.x += vx * dt;
    s.y += vy * dt;
    s.heading += yaw_rate * dt;
    return s;
  }

  /// The radius of the smallest disc about (x, y) that contains the shape.
  double bounding_radius() const {
    double r = 0.0;
    for (int i = 0; i < num_vertices; ++i) r = std::max(r, std::hypot(vertices[i].x, vertices[i].y));
    return r + radius;
  }

  /// Throws std::invalid_argument naming `where` and the field when the shape is not a valid one:
  /// a non-finite number, a negative radius (or a disc's not > 0), a vertex count outside
  /// 1..kMaxShapeVertices, a core that is not convex and counter-clockwise, or one without area
  /// and without growth (a zero-thickness segment is a line: valid; a polygon must enclose area).
  void validate(const std::string& where) const {
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      return std::string(buf);
    };
    const std::pair<const char*, double> fields[] = {{"x", x},   {"y", y},   {"heading", heading},  {"radius", radius},
                                                     {"vx", vx}, {"vy", vy}, {"yaw_rate", yaw_rate}};
    for (const auto& [name, value] : fields)
      if (!std::isfinite(value))
        throw std::invalid_argument(where + "." + name + " = " + num(value) + ": expected a finite number");
    if (num_vertices < 1 || num_vertices > kMaxShapeVertices)
      throw std::invalid_argument(where + ": " + std::to_string(num_vertices) + " vertices: expected 1 to " +
                                  std::to_string(kMaxShapeVertices));
    for (int i = 0; i < num_vertices; ++i)
      if (!std::isfinite(vertices[i].x) || !std::isfinite(vertices[i].y))
        throw std::invalid_argument(where + ".vertices[" + std::to_string(i) + "]: expected finite numbers");
    if (radius < 0.0) throw std::invalid_argument(where + ".radius = " + num(radius) + ": expected a number >= 0");
    if (num_vertices == 1 && !(radius > 0.0))
      throw std::invalid_argument(where + ".radius = " + num(radius) + ": a disc needs a radius > 0");
    if (num_vertices == 2 && std::hypot(vertices[1].x - vertices[0].x, vertices[1].y - vertices[0].y) <= 0.0)
      throw std::invalid_argument(where + ": a segment's two ends are the same point");
    if (num_vertices >= 3) {
      for (int i = 0; i < num_vertices; ++i) {
        const Point2<double>& a = vertices[i];
        const Point2<double>& b = vertices[(i + 1) % num_vertices];
        const Point2<double>& c = vertices[(i + 2) % num_vertices];
        const double turn = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if (!(turn > 0.0))
          throw std::invalid_argument(where + ": the vertices are not convex and counter-clockwise (at vertex " +
                                      std::to_string((i + 1) % num_vertices) + ")");
      }
    }
  }
  bool is_valid() const {
    try {
      validate("shape");
      return true;
    } catch (const std::invalid_argument&) {
      return false;
    }
  }
};

/// Signed distance from the point p to the shape `dt` seconds after it was observed: the Euclidean
/// distance to the grown core when outside, minus the depth to its boundary when inside (exact for
/// a core of one or two vertices, and for a polygon's core whenever p is outside it; inside a
/// polygon's core, minus the distance to its nearest edge, which is exact too).
inline double signed_distance(const Shape& shape, const Point2<double>& p, double dt = 0.0) {
  const Point2<double> local = shape.to_local(p, dt);
  const double px = local.x, py = local.y;
  const int n = shape.num_vertices;
  const auto& v = shape.vertices;
  if (n == 1) return std::sqrt((px - v[0].x) * (px - v[0].x) + (py - v[0].y) * (py - v[0].y)) - shape.radius;
  // The nearest point of the core's boundary (every edge; a two-vertex core is its one segment).
  double best = std::numeric_limits<double>::infinity();
  bool inside = n >= 3;
  for (int i = 0; i < (n == 2 ? 1 : n); ++i) {
    const Point2<double>& a = v[i];
    const Point2<double>& b = v[(i + 1) % n];
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double wx = px - a.x, wy = py - a.y;
    const double t = std::clamp((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    const double qx = wx - t * ex, qy = wy - t * ey;
    best = std::min(best, qx * qx + qy * qy);
    if (ex * wy - ey * wx < 0.0) inside = false;  // right of a counter-clockwise edge: outside
  }
  if (std::isnan(px) || std::isnan(py)) return std::numeric_limits<double>::quiet_NaN();
  const double d = std::sqrt(best);
  return (inside ? -d : d) - shape.radius;
}

/// Signed distance between the footprint rectangle placed at `pose` and the shape `dt` seconds after
/// it was observed: the gap when apart, minus the penetration depth (the shortest translation that
/// separates them) when not, as signed_distance(pose, footprint, obstacle) for a disc. Exact: two
/// convex polygons apart are nearest at a vertex of one and an edge of the other; overlapping, they
/// are separated along the normal of one of their edges (the separating-axis theorem).
inline double signed_distance(const Pose2<double>& pose, const Footprint& footprint, const Shape& shape,
                              double dt = 0.0) {
  const int n = shape.num_vertices;
  // A disc: the point's distance to the rectangle, less the radius.
  if (n == 1) return signed_distance(pose, footprint, shape.vertex(0, dt)) - shape.radius;
  // Both cores in the world: the rectangle's corners counter-clockwise, the shape's vertices.
  const std::array<Point2<double>, 4> a = footprint_corners(pose, footprint);
  Point2<double> b[kMaxShapeVertices];
  for (int i = 0; i < n; ++i) b[i] = shape.vertex(i, dt);
  const int b_edges = n == 2 ? 1 : n;
  // Separating axes: the normals of every edge of both; the least overlap along them is the
  // penetration depth when every one overlaps.
  double depth = std::numeric_limits<double>::infinity();
  bool separated = false;
  auto axis = [&](double ux, double uy) {
    const double norm = std::hypot(ux, uy);
    ux /= norm, uy /= norm;
    double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo, b_lo = a_lo, b_hi = -a_lo;
    for (const auto& p : a) a_lo = std::min(a_lo, ux * p.x + uy * p.y), a_hi = std::max(a_hi, ux * p.x + uy * p.y);
    for (int i = 0; i < n; ++i)
      b_lo = std::min(b_lo, ux * b[i].x + uy * b[i].y), b_hi = std::max(b_hi, ux * b[i].x + uy * b[i].y);
    const double overlap = std::min(a_hi - b_lo, b_hi - a_lo);
    if (overlap <= 0.0) separated = true;
    depth = std::min(depth, overlap);
  };
  for (int i = 0; i < 4; ++i) axis(-(a[(i + 1) % 4].y - a[i].y), a[(i + 1) % 4].x - a[i].x);
  for (int i = 0; i < b_edges; ++i) axis(-(b[(i + 1) % n].y - b[i].y), b[(i + 1) % n].x - b[i].x);
  if (!separated) return -depth - shape.radius;
  // Apart: the least vertex-to-edge distance, both ways.
  auto point_segment = [](const Point2<double>& p, const Point2<double>& s0, const Point2<double>& s1) {
    const double ex = s1.x - s0.x, ey = s1.y - s0.y, wx = p.x - s0.x, wy = p.y - s0.y;
    const double t = std::clamp((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    return std::hypot(wx - t * ex, wy - t * ey);
  };
  double gap = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < b_edges; ++j) gap = std::min(gap, point_segment(a[i], b[j], b[(j + 1) % n]));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 4; ++i) gap = std::min(gap, point_segment(b[j], a[i], a[(i + 1) % 4]));
  return gap - shape.radius;
}

}  // namespace mcbf
