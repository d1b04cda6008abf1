#pragma once
// Obstacles: discs in the plane, static or moving at a constant velocity.

#include <cmath>

namespace mcbf {

/// How many obstacles a controller takes per step unless it is built for another number (the
/// MaxObstacles / Capacity template parameter of Controller, SafetyFilter, simulate, the daemon):
/// fixed sizes, so that a step neither allocates nor grows. More are a status (too_many_obstacles),
/// filtered against the nearest.
constexpr int kObstacleCapacity = 32;

/// A disc obstacle. Position [m] at the time it was observed, radius [m] > 0, velocity [m/s].
struct Obstacle {
  double x = 0.0;
  double y = 0.0;
  double radius = 1.0;
  double vx = 0.0;
  double vy = 0.0;

  bool is_finite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(radius) && std::isfinite(vx) && std::isfinite(vy);
  }
  bool is_valid() const { return is_finite() && radius > 0.0; }
  /// The disc's centre `dt` seconds after it was observed.
  Obstacle advanced(double dt) const { return Obstacle{x + vx * dt, y + vy * dt, radius, vx, vy}; }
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
