#pragma once
// Where the vehicle is along a trajectory it tracks: the point of the trajectory's tractor path (the
// polyline of its tractor positions, one vertex per sample) closest to the measured tractor point,
// as the trajectory's time τ there, the arc length s travelled by then, and the distance from it.
//
// This is what makes the reference progress-indexed: the MPC tracks x_r(τ + k·T_s) from the vehicle's
// own place on the path instead of x_r(t + k·T_s), so a vehicle the safety filter holds back is not
// chased by a reference that runs on (and races to catch up when released), and the linearisation
// stays about a reference state next to the vehicle. The speed profile is then the most the vehicle
// drives from where it is, never a deadline. The same search locates the vehicle on a detour
// (detour.hpp).
//
// Bounded work: after the first call (a search of the whole trajectory, made again after reset()),
// each call searches only the samples within `behind` metres before and `ahead` metres after the
// last location, at most kMaxCells of them; continuity also keeps a path that passes near itself
// from being matched at the wrong pass. No allocation.

#include <algorithm>
#include <cmath>
#include <limits>

#include "mcbf/tracking/reference.hpp"

namespace mcbf {

/// A location on a trajectory's tractor path.
struct PathLocation {
  double time = 0.0;        ///< τ: the trajectory's time at the closest point [s]
  double arc_length = 0.0;  ///< s: path length up to the closest point [m]
  double distance = 0.0;    ///< from the tractor point to the closest point [m]
  int cell = 0;             ///< segment [sample i, sample i+1] of the closest point
};

/// Follows one vehicle along one trajectory given as samples: states (tractor point kX1, kY1) and
/// the arc length at each, uniformly `dt` apart.
template <class Model>
class TrackLocator {
 public:
  using State = typename Model::State;
  /// At most this many segments are searched per call after the first.
  static constexpr int kMaxCells = 4000;

  /// `ahead` / `behind`: the search window about the last location [m] (ahead >= the most the tractor
  /// can travel between two calls).
  explicit TrackLocator(double ahead = 15.0, double behind = 5.0) : ahead_(ahead), behind_(behind) {}

  /// The next call searches the whole trajectory (a restart, a new trajectory, a vehicle moved by hand).
  void reset() { has_last_ = false; }
  /// The next call searches the window about `p` (a location found by another locator on the same
  /// trajectory).
  void seed(const PathLocation& p) {
    last_ = p;
    has_last_ = true;
  }

  /// Locates the tractor point of `x` on the n >= 1 samples `states[i]`, `distance[i]`.
  template <class States, class Distances>
  const PathLocation& locate(const State& x, const States& states, const Distances& distance, int n, double dt) {
    const double px = x[Model::kX1], py = x[Model::kY1];
    PathLocation best;
    if (n < 2) {  // one sample: it is all there is
      best.distance = std::hypot(px - states[0][Model::kX1], py - states[0][Model::kY1]);
      return remember(best);
    }
    const int cells = n - 1;
    int lo = 0, hi = cells - 1;
    if (has_last_ && last_.cell < cells) {
      lo = hi = last_.cell;
      const double s0 = last_.arc_length;
      while (lo > 0 && distance[lo] > s0 - behind_ && last_.cell - lo < kMaxCells / 2) --lo;
      while (hi < cells - 1 && distance[hi] < s0 + ahead_ && hi - lo < kMaxCells) ++hi;
    }
    // A bound for pruning: the distance to the last location's segment (the vehicle moves little
    // between calls, so it is close to the answer). A segment whose start a is so far that
    // |p − a|² > 2·bound² + 2·|b − a|² (≥ (bound + |b − a|)²) is farther than the bound, hence than
    // the closest, and is skipped without the projection's division: the same cells are compared in
    // the same order as without it, so the result is the same.
    double bound2 = std::numeric_limits<double>::infinity();
    if (has_last_ && last_.cell >= lo && last_.cell <= hi) bound2 = segment_distance2(states, last_.cell, px, py);
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int i = lo; i <= hi; ++i) {
      const double ax = states[i][Model::kX1], ay = states[i][Model::kY1];
      const double dx = states[i + 1][Model::kX1] - ax, dy = states[i + 1][Model::kY1] - ay;
      const double len2 = dx * dx + dy * dy;
      const double fx = px - ax, fy = py - ay;
      if (fx * fx + fy * fy > 2.0 * (bound2 + len2)) continue;
      const double lambda = std::clamp(len2 > 0.0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0, 0.0, 1.0);
      const double ex = ax + lambda * dx - px, ey = ay + lambda * dy - py;
      const double d2 = ex * ex + ey * ey;
      // Strictly closer only: where the trajectory stands still (a start at rest, its end) the first
      // of the equal segments is taken, so the horizon starts where the trajectory starts moving.
      if (d2 < best_d2) {
        best_d2 = d2;
        best.cell = i;
        best.time = (i + lambda) * dt;
        best.arc_length = distance[i] + lambda * (distance[i + 1] - distance[i]);
      }
    }
    best.distance = std::sqrt(best_d2);
    return remember(best);
  }

  const PathLocation& last() const { return last_; }

 private:
  /// The squared distance from (px, py) to segment i (exactly as the search computes it).
  template <class States>
  static double segment_distance2(const States& states, int i, double px, double py) {
    const double ax = states[i][Model::kX1], ay = states[i][Model::kY1];
    const double dx = states[i + 1][Model::kX1] - ax, dy = states[i + 1][Model::kY1] - ay;
    const double len2 = dx * dx + dy * dy;
    const double lambda = std::clamp(len2 > 0.0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0, 0.0, 1.0);
    const double ex = ax + lambda * dx - px, ey = ay + lambda * dy - py;
    return ex * ex + ey * ey;
  }

  const PathLocation& remember(const PathLocation& p) {
    last_ = p;
    has_last_ = true;
    return last_;
  }
  double ahead_, behind_;
  PathLocation last_{};
  bool has_last_ = false;
};

/// The vehicle's progress along its planned reference (reference.hpp).
template <class Model>
class PathProgress {
 public:
  using State = typename Model::State;
  explicit PathProgress(const Reference<Model>& reference, double ahead = 15.0, double behind = 5.0)
      : reference_(reference), locator_(ahead, behind) {}

  void reset() { locator_.reset(); }
  /// Locates the tractor point of `x` (finite) on the reference's path.
  const PathLocation& locate(const State& x) {
    return locator_.locate(x, reference_.grid_states(), reference_.grid_distance(),
                           static_cast<int>(reference_.grid_states().size()), reference_.grid_step());
  }
  const PathLocation& last() const { return locator_.last(); }

 private:
  const Reference<Model>& reference_;
  TrackLocator<Model> locator_;
};

}  // namespace mcbf
