#pragma once
// Exact planar geometry of a body's rectangular footprint against disc obstacles: signed
// distances (for collision metrics and diagnostics — the barriers themselves use the paper's
// point-to-centre distances), the rectangle's corners (for plots) and per-state clearances.
//
// Sign convention: > 0 apart, 0 touching, < 0 overlapping. For a disc, the signed distance is
// the point signed distance of its centre minus its radius, which is exactly the gap when apart
// and exactly minus the penetration depth (the shortest translation that separates) when not.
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

/// Signed distance between the footprint rectangle at `pose` and the obstacle disc (its current
/// position; use Obstacle::advanced(dt) for a later one).
inline double signed_distance(const Pose2<double>& pose, const Footprint& footprint, const Obstacle& obstacle) {
  return signed_distance(pose, footprint, Point2<double>{obstacle.x, obstacle.y}) - obstacle.radius;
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

/// The corners of a body's footprint at state x (counter-clockwise from front-left).
template <class Model>
std::array<Point2<double>, 4> body_corners(const Model& model, const typename Model::State& x, Body body) {
  return footprint_corners(model.template pose<double>(x, body), model.footprint(body));
}

/// Signed distance between a body's footprint at state x and an obstacle disc.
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
