#pragma once
// Obstacles: discs, oriented boxes, convex polygons and segments (walls), static or moving.
//
// Every obstacle is a convex polygon "core" of 1 to kMaxShapeVertices vertices grown by a radius,
// so that one exact distance (geometry.hpp) and one smooth barrier (cbf/shape_barrier.hpp) serve
// them all: a disc is a one-vertex core grown by its radius, a wall a two-vertex core grown by half
// its thickness, a box or a polygon a core grown by 0 (or by a rounding).
//
// The core's vertices are counter-clockwise in the obstacle's own frame (x forward along its
// heading, y to the left) about its position; a moving obstacle translates at (vx, vy) and turns at
// yaw_rate about its position. Obstacle{x, y, radius, vx, vy} is a disc, as it always was.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "mcbf/model/body.hpp"

namespace mcbf {

/// How many obstacles (of any shape: a box, a 30 m wall and a disc are one each) a controller takes
/// per step unless it is built for another number (the MaxObstacles / Capacity template parameter of
/// Controller, SafetyFilter, simulate, the daemon): fixed sizes, so that a step neither allocates
/// nor grows. More are a status (too_many_obstacles), filtered against the nearest.
constexpr int kObstacleCapacity = 32;

/// The most vertices of an obstacle's core (a box has 4).
constexpr int kMaxShapeVertices = 8;

/// How an obstacle was given: what it is called in messages, scenario files and figures.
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

/// An obstacle: a convex core grown by `radius`, posed at (x, y, heading) when it was observed and
/// moving at (vx, vy, yaw_rate). The defaults are a disc of radius 1 at the origin.
struct Obstacle {
  double x = 0.0;
  double y = 0.0;
  double radius = 1.0;  ///< growth of the core [m] (> 0 for a disc, >= 0 otherwise)
  double vx = 0.0;
  double vy = 0.0;
  ShapeKind kind = ShapeKind::kDisc;
  double heading = 0.0;                                      ///< [rad]
  double yaw_rate = 0.0;                                     ///< [rad/s]
  int num_vertices = 1;                                      ///< of the core
  std::array<Point2<double>, kMaxShapeVertices> vertices{};  ///< the core's, in the obstacle's frame
  /// This obstacle's own declared bounds on its reported error (a surveyed post against a tracked
  /// animal) [m]: |centre reported − true| and |radius reported − true|. Negative: the declared
  /// default of the controller ([safety.uncertainty] obstacle_position, obstacle_radius).
  double position_error = -1.0;
  double radius_error = -1.0;

  /// A disc of `radius` about (x, y).
  static Obstacle disc(double x, double y, double radius, double vx = 0.0, double vy = 0.0) {
    return Obstacle{x, y, radius, vx, vy};
  }
  /// A box of `length` × `width` centred on (x, y), its length along `heading`.
  static Obstacle box(double x, double y, double heading, double length, double width, double vx = 0.0, double vy = 0.0,
                      double yaw_rate = 0.0) {
    Obstacle s{x, y, 0.0, vx, vy, ShapeKind::kBox, heading, yaw_rate, 4};
    const double a = 0.5 * length, b = 0.5 * width;
    s.vertices[0] = {a, b};
    s.vertices[1] = {-a, b};
    s.vertices[2] = {-a, -b};
    s.vertices[3] = {a, -b};
    return s;
  }
  /// A wall from (x0, y0) to (x1, y1), `thickness` thick (0: a line that must not be crossed).
  static Obstacle segment(double x0, double y0, double x1, double y1, double thickness) {
    Obstacle s{0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * thickness, 0.0, 0.0, ShapeKind::kSegment, 0.0, 0.0, 2};
    s.vertices[0] = {x0 - s.x, y0 - s.y};
    s.vertices[1] = {x1 - s.x, y1 - s.y};
    return s;
  }
  /// A convex polygon of `count` world vertices (counter-clockwise), posed at their mean.
  static Obstacle polygon(const Point2<double>* world, int count) {
    Obstacle s{0.0, 0.0, 0.0, 0.0, 0.0, ShapeKind::kPolygon, 0.0, 0.0, count};
    if (count < 1 || count > kMaxShapeVertices) return s;  // validate() names it
    for (int i = 0; i < count; ++i) s.x += world[i].x / count, s.y += world[i].y / count;
    for (int i = 0; i < count; ++i) s.vertices[i] = {world[i].x - s.x, world[i].y - s.y};
    return s;
  }

  bool is_disc() const { return kind == ShapeKind::kDisc; }

  /// Vertex i of the core in the world, `dt` seconds after it was observed.
  Point2<double> vertex(int i, double dt = 0.0) const {
    const double psi = heading + yaw_rate * dt;
    const double c = std::cos(psi), s = std::sin(psi);
    const Point2<double>& v = vertices[i];
    return {x + vx * dt + c * v.x - s * v.y, y + vy * dt + s * v.x + c * v.y};
  }

  /// The world point p in the obstacle's own frame, `dt` seconds after it was observed.
  Point2<double> to_local(const Point2<double>& p, double dt = 0.0) const {
    const double psi = heading + yaw_rate * dt;
    const double c = std::cos(psi), s = std::sin(psi);
    const double dx = p.x - (x + vx * dt), dy = p.y - (y + vy * dt);
    return {c * dx + s * dy, -s * dx + c * dy};
  }

  /// The obstacle `dt` seconds after it was observed (pose advanced, velocities kept).
  Obstacle advanced(double dt) const {
    Obstacle s = *this;
    s.x += vx * dt;
    s.y += vy * dt;
    s.heading += yaw_rate * dt;
    return s;
  }

  /// The radius of the smallest disc about (x, y) that contains the obstacle.
  double bounding_radius() const {
    double r = 0.0;
    for (int i = 0; i < num_vertices; ++i) r = std::max(r, std::hypot(vertices[i].x, vertices[i].y));
    return r + radius;
  }

  /// The fastest any point of the obstacle moves [m/s]: its speed, plus its turn rate times its
  /// bounding radius (exactly its speed for a disc, which does not turn).
  double speed_bound() const { return std::hypot(vx, vy) + std::abs(yaw_rate) * bounding_radius(); }

  bool is_finite() const {
    bool finite = std::isfinite(x) && std::isfinite(y) && std::isfinite(radius) && std::isfinite(vx) &&
                  std::isfinite(vy) && std::isfinite(heading) && std::isfinite(yaw_rate) &&
                  std::isfinite(position_error) && std::isfinite(radius_error);
    for (int i = 0; i < num_vertices && i < kMaxShapeVertices; ++i)
      finite = finite && std::isfinite(vertices[i].x) && std::isfinite(vertices[i].y);
    return finite;
  }
  /// Whether validate() would pass; allocates nothing (the control step calls it).
  bool is_valid() const {
    return check([](const char*, int, const double*, const char*) {});
  }
  /// Throws std::invalid_argument naming `where` and the field when the obstacle is not a valid one:
  /// a non-finite number, a negative radius (or a disc's not > 0), a vertex count outside
  /// 1..kMaxShapeVertices, a core that is not convex and counter-clockwise, or a segment whose ends
  /// are one point. A zero-thickness segment is a line, and valid.
  void validate(const std::string& where) const {
    check([&](const char* field, int index, const double* value, const char* why) {
      std::string message = where + field;
      if (index >= 0) message += "[" + std::to_string(index) + "]";
      if (value) {
        char buf[32];
        std::snprintf(buf, sizeof buf, " = %g", *value);
        message += buf;
      }
      throw std::invalid_argument(message + ": " + why);
    });
  }

 private:
  /// Calls report(field, index or -1, value or nullptr, why) on the first defect; returns whether
  /// there was none.
  template <class Report>
  bool check(Report&& report) const {
    const std::pair<const char*, double> fields[] = {{".x", x},
                                                     {".y", y},
                                                     {".heading", heading},
                                                     {".radius", radius},
                                                     {".vx", vx},
                                                     {".vy", vy},
                                                     {".yaw_rate", yaw_rate},
                                                     {".position_error", position_error},
                                                     {".radius_error", radius_error}};
    for (const auto& [name, value] : fields)
      if (!std::isfinite(value)) return report(name, -1, &value, "expected a finite number"), false;
    if (kind != ShapeKind::kDisc && kind != ShapeKind::kBox && kind != ShapeKind::kPolygon &&
        kind != ShapeKind::kSegment) {
      const double k = static_cast<int>(kind);
      return report(".kind", -1, &k, "expected disc (0), box (1), polygon (2) or segment (3)"), false;
    }
    if (num_vertices < 1 || num_vertices > kMaxShapeVertices) {
      const double n = num_vertices;
      return report(".num_vertices", -1, &n, "expected 1 to 8"), false;
    }
    for (int i = 0; i < num_vertices; ++i)
      if (!std::isfinite(vertices[i].x) || !std::isfinite(vertices[i].y))
        return report(".vertices", i, nullptr, "expected finite numbers"), false;
    if (radius < 0.0) return report(".radius", -1, &radius, "expected a number >= 0"), false;
    if (num_vertices == 1 && !(radius > 0.0)) return report(".radius", -1, &radius, "a disc needs a radius > 0"), false;
    if (num_vertices == 2 && !(std::hypot(vertices[1].x - vertices[0].x, vertices[1].y - vertices[0].y) > 0.0))
      return report("", -1, nullptr, "a segment's two ends are the same point"), false;
    if (num_vertices >= 3)
      for (int i = 0; i < num_vertices; ++i) {
        const Point2<double>& a = vertices[i];
        const Point2<double>& b = vertices[(i + 1) % num_vertices];
        const Point2<double>& c = vertices[(i + 2) % num_vertices];
        const double turn = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
        if (!(turn > 0.0))
          return report(".vertices", (i + 1) % num_vertices, nullptr,
                        "the core is not convex and counter-clockwise there"),
                 false;
      }
    return true;
  }
};

/// A read-only view of obstacles owned elsewhere (an array, a std::vector, an LCM message...).
struct ObstacleView {
  const Obstacle* data = nullptr;
  int count = 0;

  const Obstacle& operator[](int i) const { return data[i]; }
  const Obstacle* begin() const { return data; }
  const Obstacle* end() const { return data + count; }
  int size() const { return count; }
};

}  // namespace mcbf
