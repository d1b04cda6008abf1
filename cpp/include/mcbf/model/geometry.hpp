#pragma once
// Exact planar geometry of a body's rectangular footprint against obstacles of every shape (discs,
// boxes, polygons, walls: obstacle.hpp): signed distances (for the judge, the backup check and the
// collision metrics — the barriers use smooth lower bounds of them), the rectangle's corners (for
// plots) and per-state clearances.
//
// Sign convention: > 0 apart, 0 touching, < 0 overlapping: exactly the gap when apart and exactly
// minus the penetration depth (the shortest translation that separates) when not. For a disc, that
// is the point signed distance of its centre minus its radius.
// Nothing here allocates; a NaN argument gives a NaN result.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "mcbf/model/body.hpp"
#include "mcbf/model/obstacle.hpp"

namespace mcbf {

/// Signed distance from point p to the footprint rectangle placed at `pose`: the Euclidean
/// distance to the rectangle when outside, minus the distance to its boundary when inside.
inline double signed_distance(const Pose2<double>& pose, const Footprint& footprint, const Point2<double>& p) {
  // The point in the body frame (x forward, y left), relative to the rectangle's centre.
  const double c = std::cos(pose.heading), s = std::sin(pose.heading);
  const double dx = p.x - pose.x, dy = p.y - pose.y;
  const double half_length = 0.5 * (footprint.ahead + footprint.behind);
  const double centre = 0.5 * (footprint.ahead - footprint.behind);
  const double lx = c * dx + s * dy - centre;
  const double ly = -s * dx + c * dy;
  // Box signed-distance: per-axis excess over the half extents.
  const double qx = std::abs(lx) - half_length;
  const double qy = std::abs(ly) - 0.5 * footprint.width;
  const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
  const double inside = std::min(std::max(qx, qy), 0.0);
  return outside + inside;
}

/// The rectangle's corners, counter-clockwise: front-left, rear-left, rear-right, front-right.
inline std::array<Point2<double>, 4> footprint_corners(const Pose2<double>& pose, const Footprint& footprint) {
  const double c = std::cos(pose.heading), s = std::sin(pose.heading);
  const double hw = 0.5 * footprint.width;
  const double along[4] = {footprint.ahead, -footprint.behind, -footprint.behind, footprint.ahead};
  const double across[4] = {hw, hw, -hw, -hw};
  std::array<Point2<double>, 4> corners;
  for (int i = 0; i < 4; ++i)
    corners[i] = Point2<double>{pose.x + c * along[i] - s * across[i], pose.y + s * along[i] + c * across[i]};
  return corners;
}

/// Signed distance from a point given in the obstacle's own frame (Obstacle::to_local) to the obstacle:
/// the Euclidean distance to the grown core when outside, minus the depth to its boundary when inside
/// (exact for a core of one or two vertices, and for a polygon's core whenever p is outside it; inside
/// a polygon's core, minus the distance to its nearest edge, which is exact too).
inline double signed_distance_local(const Obstacle& o, const Point2<double>& local) {
  const double px = local.x, py = local.y;
  const int n = o.num_vertices;
  const auto& v = o.vertices;
  if (n == 1) return std::sqrt((px - v[0].x) * (px - v[0].x) + (py - v[0].y) * (py - v[0].y)) - o.radius;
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
  return (inside ? -d : d) - o.radius;
}

/// Signed distance from the point p (world) to the obstacle `dt` seconds after it was observed.
inline double signed_distance(const Obstacle& o, const Point2<double>& p, double dt = 0.0) {
  return signed_distance_local(o, o.to_local(p, dt));
}

/// Signed distance between the footprint rectangle placed at `pose` and the obstacle `dt` seconds after
/// it was observed: the gap when apart, minus the penetration depth (the shortest translation that
/// separates them) when not, as signed_distance(pose, footprint, obstacle) for a disc. Exact: two
/// convex polygons apart are nearest at a vertex of one and an edge of the other; overlapping, they
/// are separated along the normal of one of their edges (the separating-axis theorem).
inline double signed_distance(const Pose2<double>& pose, const Footprint& footprint, const Obstacle& o,
                              double dt = 0.0) {
  const int n = o.num_vertices;
  // A disc: the point's distance to the rectangle, less the radius.
  if (n == 1) return signed_distance(pose, footprint, o.vertex(0, dt)) - o.radius;
  // Both cores in the world: the rectangle's corners counter-clockwise, the obstacle's vertices.
  const std::array<Point2<double>, 4> a = footprint_corners(pose, footprint);
  Point2<double> b[kMaxShapeVertices];
  for (int i = 0; i < n; ++i) b[i] = o.vertex(i, dt);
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
  if (!separated) return -depth - o.radius;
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
  return gap - o.radius;
}

/// The corners of a body's footprint at state x (counter-clockwise from front-left).
template <class Model>
std::array<Point2<double>, 4> body_corners(const Model& model, const typename Model::State& x, Body body) {
  return footprint_corners(model.template pose<double>(x, body), model.footprint(body));
}

/// Signed distance between a body's footprint at state x and an obstacle (as it was observed).
template <class Model>
double clearance(const Model& model, const typename Model::State& x, Body body, const Obstacle& obstacle) {
  return signed_distance(model.template pose<double>(x, body), model.footprint(body), obstacle);
}

/// The smallest clearance over both bodies and a set of obstacles, and where it occurs.
struct MinClearance {
  double distance = std::numeric_limits<double>::infinity();  ///< +inf when there are no obstacles
  Body body = Body::kTractor;
  int obstacle = -1;  ///< index into the obstacle view, -1 when there are none
};

/// The closest (body, obstacle) pair at state x; bounded work: 2 × obstacles.size() distances.
template <class Model>
MinClearance min_clearance(const Model& model, const typename Model::State& x, ObstacleView obstacles) {
  MinClearance best;
  for (int b = 0; b < kNumBodies; ++b) {
    const Body body = static_cast<Body>(b);
    const Pose2<double> pose = model.template pose<double>(x, body);
    const Footprint& footprint = model.footprint(body);
    for (int k = 0; k < obstacles.size(); ++k) {
      const double d = signed_distance(pose, footprint, obstacles[k]);
      // A NaN (a non-finite obstacle or state) wins and sticks, so it shows up instead of hiding.
      if (std::isnan(best.distance)) return best;
      if (std::isnan(d) || d < best.distance) best = MinClearance{d, body, k};
    }
  }
  return best;
}

}  // namespace mcbf
