#pragma once
// Where the vehicle is along its reference: the point of the reference's tractor path (the polyline
// of the reference trajectory's tractor positions, one vertex per grid instant) closest to the
// measured tractor point, as the reference time τ at which the reference passes there, the arc
// length s travelled by then, and the distance from the path.
//
// This is what makes the reference progress-indexed: the MPC tracks x_r(τ + k·T_s) from the vehicle's
// own place on the path instead of x_r(t + k·T_s), so a vehicle the safety filter holds back is not
// chased by a reference that runs on (and races to catch up when released), and the linearisation
// stays about a reference state next to the vehicle. The speed profile is then the most the vehicle
// drives from where it is, never a deadline.
//
// Bounded work: after the first call (a search of the whole path, made again after reset()), each
// call searches only the cells within `behind` metres before and `ahead` metres after the last
// location, and at most kMaxCells of them; continuity also keeps a path that passes near itself
// from being matched at the wrong pass. No allocation.

#include <algorithm>
#include <cmath>
#include <limits>

#include "mcbf/tracking/reference.hpp"

namespace mcbf {

/// A location on the reference path.
struct PathLocation {
  double time = 0.0;        ///< τ: the reference time at the closest point [s]
  double arc_length = 0.0;  ///< s: path length up to the closest point [m]
  double distance = 0.0;    ///< from the tractor point to the closest point [m]
  int cell = 0;             ///< grid cell [t_i, t_i+1) of the closest point
};

template <class Model>
class PathProgress {
 public:
  using State = typename Model::State;
  /// At most this many grid cells are searched per call after the first.
  static constexpr int kMaxCells = 4000;

  /// `ahead` / `behind`: the search window about the last location [m] (ahead >= the most the tractor
  /// can travel between two calls).
  explicit PathProgress(const Reference<Model>& reference, double ahead = 15.0, double behind = 5.0)
      : reference_(reference), ahead_(ahead), behind_(behind) {}

  /// The next call searches the whole path (a restart, or a vehicle moved by hand).
  void reset() { has_last_ = false; }

  /// Locates the tractor point of `x` (finite) on the path.
  const PathLocation& locate(const State& x) {
    const auto& states = reference_.grid_states();
    const auto& distance = reference_.grid_distance();
    const int cells = static_cast<int>(states.size()) - 1;
    const double px = x[Model::kX1], py = x[Model::kY1];
    int lo = 0, hi = cells - 1;
    if (has_last_) {
      lo = hi = last_.cell;
      const double s0 = last_.arc_length;
      while (lo > 0 && distance[lo] > s0 - behind_ && last_.cell - lo < kMaxCells / 2) --lo;
      while (hi < cells - 1 && distance[hi] < s0 + ahead_ && hi - lo < kMaxCells) ++hi;
    }
    PathLocation best;
    double best_d2 = std::numeric_limits<double>::infinity();
    if (cells < 1) {  // a reference of one instant: its start is all there is
      best.distance = std::hypot(px - states[0][Model::kX1], py - states[0][Model::kY1]);
      last_ = best;
      has_last_ = true;
      return last_;
    }
    for (int i = lo; i <= hi; ++i) {
      const double ax = states[i][Model::kX1], ay = states[i][Model::kY1];
      const double dx = states[i + 1][Model::kX1] - ax, dy = states[i + 1][Model::kY1] - ay;
      const double len2 = dx * dx + dy * dy;
      double lambda = len2 > 0.0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
      lambda = std::clamp(lambda, 0.0, 1.0);
      const double ex = ax + lambda * dx - px, ey = ay + lambda * dy - py;
      const double d2 = ex * ex + ey * ey;
      // Strictly closer only: where the reference stands still (its start at rest, its end) the
      // first of the equal cells is taken, so the horizon starts where the reference starts moving.
      if (d2 < best_d2) {
        best_d2 = d2;
        best.cell = i;
        best.time = (i + lambda) * reference_.grid_step();
        best.arc_length = distance[i] + lambda * (distance[i + 1] - distance[i]);
      }
    }
    best.distance = std::sqrt(best_d2);
    last_ = best;
    has_last_ = true;
    return last_;
  }

  const PathLocation& last() const { return last_; }

 private:
  const Reference<Model>& reference_;
  double ahead_, behind_;
  PathLocation last_{};
  bool has_last_ = false;
};

}  // namespace mcbf
