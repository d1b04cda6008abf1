#pragma once
// Getting past: a local detour when the path ahead is obstructed.
//
// The safety filter only ever deflects the nominal input. Near an obstacle that is what it is for: a
// path that grazes a safety distance is handled by the filter pushing the vehicle out a little. But
// if the reference runs through an obstacle (or between two that leave no room), the MPC keeps
// pulling the vehicle back into it and the two fight until the vehicle stops. The detour planner
// looks ahead: it drives the model along the path (rollout.hpp) among the obstacles and measures how
// deep a barrier point would get into its safety distance (clearance ρ + obstacle radius + a margin).
// Conflicts closer than kClusterGap along the path form one stretch; a stretch is an obstruction
// when its depth at rest (without the filter's speed term, which the filter gets by slowing down)
// reaches `trigger_depth` (more than the filter should fix by deflection), or when obstacles on both
// sides of the path overlap at rest (a gap too narrow to pass at any speed).
// The planner goes around the first obstruction only: a shallow conflict before it (a gate the
// filter squeezes the vehicle through) or another obstruction after it (planned for once the vehicle
// is back on its path) must not rule out every detour around this one. It tries the path shifted
// sideways around the obstruction and back, smallest offset first on either side (the side away from
// the first obstacle first where they tie; never so far to the inside of a curve that it cuts the
// curve). The offsets are seeded by geometry: on each side, the smallest shift that takes the
// path's point beside each of the obstruction's obstacles out of that obstacle's safety distance plus
// the margin (each obstacle an interval of the lateral coordinate; the shift is the least one outside
// them all), then 0.25, 0.5 and 1 m more, then the listed `offsets` that are larger still. So a disc
// beside the path is passed by about what it needs, not by the next step of a coarse list. Leaving
// the path only after the shallow conflicts before the obstruction and back on it before the next
// stretch of conflict (or, where there is no room for that, round the next stretch too if it
// obstructs as well). Each candidate is checked by the same forward simulation: every barrier point
// clear of the obstruction's obstacles by its safety distance plus the margin (moving ones moved at
// their velocity), of any other by the safety distance itself (those of the shallow conflicts before
// it may be approached as closely as on the path, up to `trigger_depth` into the margin), the articulation
// within its limit, every state accepted by the caller's check (the controller's:
// inside every level set of the safety filter's barriers, so that the filter has nothing to correct
// and does not push the vehicle to the other side), the vehicle back on the path at the end. The
// first candidate that passes is the detour; the MPC then tracks its samples (a trajectory of the
// model) until it has rejoined the path. A candidate whose ramp back ends beyond the path's end is not
// tried: it would leave the vehicle beside the goal. Where no candidate passes, the planner says so and the
// vehicle stays on its path: the filter stops it and the controller reports `blocked`. A detour only
// moves forward along the path, so nothing loops.
//
// Work: a check is one rollout over `lookahead` metres, once per `check_period`; once the path is
// found obstructed, the candidates (at most 2·(4 + |offsets|) rollouts) are spread over the control steps
// that follow, `candidates_per_step` at a time, each from the vehicle as it is then. Storage is
// sized at construction; nothing allocates afterwards.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mcbf/cbf/shape_barrier.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/tracking/rollout.hpp"

namespace mcbf {

/// What the planner does, and how far it looks (the scenario's [detour] table).
struct DetourSettings {
  bool enabled = true;
  std::vector<double> offsets{0.5, 1.0, 1.5, 2.5, 4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 13.0};  ///< |offsets| tried [m]
  double trigger_depth = 0.5;   ///< a conflict this deep into a safety distance obstructs the path [m]
  bool level_sets = false;      ///< the caller's check applies too (see try_candidates())
  int candidates_per_step = 2;  ///< candidates tried per control step while searching (bounded work)
  double max_curvature = 0.08;  ///< curvature the offset's ramps may add to the path's [1/m]
  double lookahead = 60.0;      ///< path checked ahead of the vehicle [m]
  double check_period = 1.0;    ///< between checks [s]
  double margin = 0.3;          ///< added to every safety distance in the checks [m]
  double rejoin = 10.0;         ///< path followed after a detour's ramp back, part of the detour [m]
  RolloutSettings rollout{};
};

/// A point the planner keeps clear of the obstacles: the safety filter's barrier points.
struct ClearancePoint {
  Body body = Body::kTractor;
  double offset = 0.0;     ///< [m] ahead of the body's reference point
  double clearance = 1.0;  ///< ρ [m]
  /// γ [s²] of the filter's speed term (cbf/config.hpp): at speed v the point keeps
  /// sqrt((ρ + r)² + γ v²) from an obstacle's centre.
  double speed_weight = 0.0;
};

enum class DetourOutcome : int {
  kClear = 0,      ///< the path ahead is clear: no detour needed
  kDetour = 1,     ///< obstructed; a detour was found (detour())
  kNoDetour = 2,   ///< obstructed, and no candidate passed
  kSearching = 3,  ///< obstructed; candidates remain to be tried (try_candidates())
};

template <class Model>
class DetourPlanner {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  static constexpr int kMaxPoints = kMaxBarrierPoints;  ///< the filter's
  /// Conflicts farther apart than this along the path are separate stretches [m]: room for the
  /// vehicle to be back on its path between them.
  static constexpr double kClusterGap = 10.0;

  DetourPlanner(const Model& model, const Reference<Model>& reference, const std::vector<ClearancePoint>& points,
                const DetourSettings& settings, int max_obstacles = kObstacleCapacity)
      : model_(model),
        settings_(settings),
        rollout_(model, reference, settings.rollout),
        moved_(max_obstacles),
        shallow_(max_obstacles, 0),
        stretch_(max_obstacles, 0),
        beside_(max_obstacles) {
    if (points.size() > static_cast<std::size_t>(kMaxPoints))
      throw std::invalid_argument("detour: " + std::to_string(points.size()) + " barrier points, the planner holds " +
                                  std::to_string(kMaxPoints));
    num_points_ = static_cast<int>(points.size());
    for (int i = 0; i < num_points_; ++i) points_[i] = points[i];
    // Samples for the longest detour: the lookahead, two ramps of the largest offset and the rejoin,
    // at the slowest sane speed of 1 m/s (more is cut short, and then not accepted).
    double largest = 0.0;
    for (double d : settings.offsets) largest = std::max(largest, std::abs(d));
    largest_offset_ = largest;
    candidates_.resize(2 * (kSeededOffsets + settings.offsets.size()));
    intervals_.resize(max_obstacles);
    const double span = settings.lookahead + 2.0 * ramp_length(largest) + settings.rejoin + 20.0;
    const int capacity = static_cast<int>(std::ceil(span / (1.0 * settings.rollout.dt))) + 2;
    work_.resize(capacity);
    best_.resize(capacity);
    const double l2 = reference.model().params().l2;
    trailer_reach_ = l2;
    for (int i = 0; i < num_points_; ++i)
      if (points_[i].body == Body::kTrailer) trailer_reach_ = std::max(trailer_reach_, l2 + points_[i].clearance);
  }

  bool enabled() const { return settings_.enabled && num_points_ > 0; }
  const DetourSettings& settings() const { return settings_; }

  /// Checks the path ahead of the vehicle (state x, last input u, place `p` on the path) among the
  /// obstacles as they are now: kClear, or kSearching when it is obstructed (then try_candidates()).
  DetourOutcome check(const State& x, const Input& u, const PathLocation& p, ObstacleView obstacles) {
    candidates_tried_ = 0;
    next_candidate_ = 0;
    chosen_offset_ = 0.0;
    // The path as it is: its stretches of conflict within the lookahead, up to the first that
    // obstructs it (its extent [first_, last_]; the obstacles of shallow stretches before it: shallow_).
    Stretch current;
    bool found = false;
    passed_end_ = -1.0;
    next_first_ = next_last_ = std::numeric_limits<double>::infinity();
    next_obstructs_ = false;
    std::fill(stretch_.begin(), stretch_.end(), 0);
    std::fill(shallow_.begin(), shallow_.end(), 0);
    std::fill(beside_.begin(), beside_.end(), Beside{});
    const auto obstructs = [&](const Stretch& c) {
      return c.first >= 0.0 && (c.static_depth >= settings_.trigger_depth || c.squeezed);
    };
    const double s_end = std::min(p.arc_length + settings_.lookahead, rollout_.path().length());
    rollout_.run(
        x, u, LateralOffset{}, s_end, work_,
        [&](int k, double t, const State& xs) {
          const double s = work_.path_s[k];
          if (current.first >= 0.0 && s - current.last > kClusterGap) {
            if (obstructs(current)) found = true;
            if (!found) {  // a shallow stretch: the filter's job; the detour may approach its obstacles
              passed_end_ = current.last;
              for (size_t o = 0; o < stretch_.size(); ++o)
                if (stretch_[o] != 0) shallow_[o] = 1;
              current = Stretch{};
              std::fill(stretch_.begin(), stretch_.end(), 0);
            }
          }
          const Conflicts c = conflicts(xs, t, obstacles, s, found ? nullptr : stretch_.data());
          if (!found) note_beside(s, t, obstacles);
          if (found) {  // past the obstruction: where the next stretch begins, and its obstacles
            if (c.deepest >= 0 && (!std::isfinite(next_first_) || s - next_last_ <= kClusterGap)) {
              if (!std::isfinite(next_first_)) next_first_ = s;
              next_last_ = s;
              next_obstructs_ = next_obstructs_ || c.static_depth >= settings_.trigger_depth || squeezed(c);
            }
            return true;
          }
          if (c.deepest >= 0) {
            if (current.first < 0.0) {
              current.first = s;
              current.obstacle = c.deepest;
            }
            current.last = s;
            current.static_depth = std::max(current.static_depth, c.static_depth);
            if (c.depth > current.depth) {
              current.depth = c.depth;
              current.deepest_s = s;
            }
            // Both sides deeper together than the two margins: the safety distances themselves overlap.
            current.squeezed = current.squeezed || squeezed(c);
          }
          return true;
        },
        &p);
    found = found || obstructs(current);
    first_ = found ? current.first : -1.0;
    last_ = found ? current.last : -1.0;
    deepest_s_ = current.deepest_s;
    first_obstacle_ = found ? current.obstacle : -1;
    depth_ = found ? current.depth : 0.0;
    if (!found) return DetourOutcome::kClear;
    side_ = obstacle_side(obstacles[first_obstacle_], first_);
    order_candidates();
    return DetourOutcome::kSearching;
  }

  /// After check() said kSearching: tries at most `budget` more candidates from the vehicle as it is
  /// now (state x, input u, place p) — smallest offset first (see order_candidates()). kDetour: found (detour());
  /// kNoDetour: none passed; kSearching: candidates remain. `accept(x, obstacles)` (the obstacles moved to the state's
  /// time) must hold on every state of a candidate.
  template <class Accept>
  DetourOutcome try_candidates(const State& x, const Input& u, const PathLocation& p, ObstacleView obstacles,
                               Accept&& accept, int budget) {
    const int total = num_candidates_;
    for (; next_candidate_ < total && budget > 0; ++next_candidate_) {
      LateralOffset d = offset_around(candidates_[next_candidate_], p.arc_length);
      // Back on the path before the next stretch of conflict, if there is room; if not, round it too
      // where it obstructs, or into it where it is shallow (its obstacles are then kept outside
      // their safety distances, see blocked()).
      double end = std::min(d.s3 + settings_.rejoin, std::max(d.s3 + 1.0, next_first_ - 2.0));
      if (d.s3 > next_first_ - 2.0 && next_obstructs_) {
        d.s2 = std::max(d.s2, next_last_ + trailer_reach_ + 3.0);
        d.s3 = d.s2 + ramp_length(d.offset);
        end = d.s3 + settings_.rejoin;
      }
      // No room left, or it would cut a curve, or it would not be back on the path before its end (the
      // vehicle would be left beside the goal, where the path's own stop holds it: not taken).
      if (d.s1 <= p.arc_length || cuts_a_curve(d) || d.s3 > rollout_.path().length()) continue;
      end = std::min(end, rollout_.path().length());
      --budget;
      ++candidates_tried_;
      const bool passed = rollout_.run(
          x, u, d, end, work_,
          [&](int /*k*/, double t, const State& xs) {
            return !blocked(xs, t, obstacles) && std::abs(xs[Model::kPsi]) <= 0.98 * psi_max() &&
                   (!settings_.level_sets || accept(xs, moved(obstacles, t)));
          },
          &p);
      if (!passed || work_.count < 2 || work_.path_s[work_.count - 1] < end - 1e-6) continue;
      std::swap(work_, best_);
      chosen_offset_ = d.offset;
      next_candidate_ = total;
      return DetourOutcome::kDetour;
    }
    return next_candidate_ < total ? DetourOutcome::kSearching : DetourOutcome::kNoDetour;
  }

  /// The remaining samples of a detour (from index `from`) are still clear of the obstacles as they
  /// are now (`elapsed`: seconds since the detour began, so moving obstacles are moved back to it).
  bool still_clear(const RolloutSamples<Model>& detour, int from, double elapsed, ObstacleView obstacles) const {
    for (int k = std::max(from, 0); k < detour.count; ++k) {
      ++rechecked_samples_;
      if (blocked(detour.states[k], k * detour.dt - elapsed, obstacles)) return false;
    }
    return true;
  }

  /// The obstacles moved at their velocities by t seconds (what a state of a rollout at t sees).
  ObstacleView moved(ObstacleView obstacles, double t) {
    const int n = std::min(obstacles.size(), static_cast<int>(moved_.size()));
    for (int o = 0; o < n; ++o) moved_[o] = obstacles[o].advanced(t);
    return ObstacleView{moved_.data(), n};
  }

  /// The last detour found (valid after try_candidates() returned kDetour; swap it out to keep it).
  RolloutSamples<Model>& detour() { return best_; }
  double chosen_offset() const { return chosen_offset_; }
  /// Samples examined so far (a cost counter): integrated by every check and candidate, and those
  /// of a detour being driven re-checked against the obstacles (still_clear()).
  long lookahead_samples() const { return rollout_.samples() + rechecked_samples_; }
  int candidates_tried() const { return candidates_tried_; }
  /// The signed offsets to be tried after the last check, in order (left of the path > 0) [m].
  const double* candidate_offsets() const { return candidates_.data(); }
  int num_candidate_offsets() const { return num_candidates_; }
  /// The obstruction of the last check: its first obstacle's index (-1: none), the path's arc length
  /// where it begins, and its deepest intrusion into a safety distance [m].
  int conflict_obstacle() const { return first_obstacle_; }
  double conflict_arc_length() const { return first_; }
  double conflict_depth() const { return depth_; }

 private:
  struct Conflicts {
    int deepest = -1;    ///< the obstacle of the deepest conflict (-1: none)
    double depth = 0.0;  ///< how far inside its safety distance (plus margin) [m]
    /// The same without the speed term: how far inside clearance + radius + margin [m]. What the
    /// speed term adds, the filter gets by slowing down; only this much is a reason to leave the path.
    double static_depth = 0.0;
    double left = 0.0, right = 0.0;  ///< the deepest conflict on each side of the path, without the speed term [m]
  };
  /// A stretch of the path along which barrier points conflict with obstacles.
  struct Stretch {
    double first = -1.0, last = -1.0;     ///< its extent along the path [m] (first < 0: none yet)
    double depth = 0.0, deepest_s = 0.0;  ///< its deepest intrusion and where [m]
    double static_depth = 0.0;            ///< its deepest intrusion without the speed term [m]
    int obstacle = -1;                    ///< the deepest obstacle at its first sample
    bool squeezed = false;                ///< obstacles on both sides left no gap between their safety distances
  };

  /// Where the path passes an obstacle closest: the path's point there and the extent of the obstacle's
  /// signed lateral coordinate from it (left > 0; one number for a disc, its centre's), with the safety
  /// distance it asks at the path's speed.
  struct Beside {
    double distance = std::numeric_limits<double>::infinity();
    double lateral_lo = 0.0, lateral_hi = 0.0;
    double reach = 0.0;  ///< the largest safety distance of a barrier point, plus the margin [m]
  };
  /// Offsets seeded by geometry per side: the least clearing shift and these steps beyond it [m] (the
  /// rollout's tracking of the ramps swings out and back by a few tenths of a metre).
  static constexpr double kSeedSteps[] = {0.0, 0.25, 0.5, 1.0};
  static constexpr std::size_t kSeededOffsets = sizeof(kSeedSteps) / sizeof(kSeedSteps[0]);

  /// For every obstacle: whether the path's point at s (reached at t) is the closest to it so far.
  void note_beside(double s, double t, ObstacleView obstacles) {
    double px, py, h, v;
    rollout_.path().at(s, px, py, h, v);
    const int n = std::min(obstacles.size(), static_cast<int>(beside_.size()));
    for (int o = 0; o < n; ++o) {
      const Obstacle& ob = obstacles[o];
      if (!ob.is_valid()) continue;
      const double ox = ob.x + ob.vx * t, oy = ob.y + ob.vy * t;
      const double dist = ob.is_disc() ? std::hypot(ox - px, oy - py) : signed_distance(ob, {px, py}, t);
      Beside& b = beside_[o];
      if (dist >= b.distance) continue;
      b.distance = dist;
      auto lateral = [&](double qx, double qy) { return std::cos(h) * (qy - py) - std::sin(h) * (qx - px); };
      b.lateral_lo = b.lateral_hi = lateral(ox, oy);
      if (!ob.is_disc())
        for (int j = 0; j < ob.num_vertices; ++j) {
          const Point2<double> w = ob.vertex(j, t);
          b.lateral_lo = std::min(b.lateral_lo, lateral(w.x, w.y));
          b.lateral_hi = std::max(b.lateral_hi, lateral(w.x, w.y));
        }
      if (!ob.is_disc()) b.lateral_lo -= ob.radius, b.lateral_hi += ob.radius;
      b.reach = 0.0;
      for (int i = 0; i < num_points_; ++i) b.reach = std::max(b.reach, safety_distance(i, ob, v));
    }
  }

  /// The least shift to side `sign` (+1 left, −1 right) outside every interval [e − reach, e + reach]
  /// of the obstruction's obstacles' lateral coordinates e (measured towards that side).
  double least_clearing_shift(double sign) {
    int n = 0;
    for (std::size_t o = 0; o < stretch_.size() && o < beside_.size(); ++o) {
      if (stretch_[o] == 0 || !std::isfinite(beside_[o].distance)) continue;
      const double a = sign * beside_[o].lateral_lo, b = sign * beside_[o].lateral_hi;
      intervals_[n++] = {std::min(a, b) - beside_[o].reach, std::max(a, b) + beside_[o].reach};
    }
    std::sort(intervals_.begin(), intervals_.begin() + n);
    double shift = 0.0;
    for (int k = 0; k < n; ++k)
      if (intervals_[k].first < shift && intervals_[k].second > shift) shift = intervals_[k].second;
    return shift;
  }

  /// The candidates of the obstruction just found, in the order they are tried: on each side the
  /// least clearing shift (at least the smallest listed offset) and 0.25, 0.5 and 1 m more, then the
  /// listed offsets larger than those, none beyond the largest listed; both sides merged by size,
  /// the side away from the first obstacle first where they tie.
  void order_candidates() {
    double smallest = largest_offset_;
    for (double d : settings_.offsets) smallest = std::min(smallest, std::abs(d));
    num_candidates_ = 0;
    for (int k = 0; k < 2; ++k) {
      const double sign = k == 0 ? -side_ : side_;
      const double least = std::max(least_clearing_shift(sign), smallest);
      double last = 0.0;
      for (std::size_t j = 0; j < kSeededOffsets; ++j) {
        last = least + kSeedSteps[j];
        if (last <= largest_offset_) candidates_[num_candidates_++] = sign * last;
      }
      for (double d : settings_.offsets)
        if (std::abs(d) > last + 1e-9) candidates_[num_candidates_++] = sign * std::abs(d);
    }
    // An insertion sort: stable (at a tie the side away from the first obstacle, added first, stays
    // first) and, unlike std::stable_sort, never allocates.
    for (int i = 1; i < num_candidates_; ++i)
      for (int j = i; j > 0 && std::abs(candidates_[j]) < std::abs(candidates_[j - 1]) - 1e-9; --j)
        std::swap(candidates_[j], candidates_[j - 1]);
  }

  /// The barrier points of state x, computed once per sample (each costs the trigonometry of its
  /// body) and then measured against every obstacle.
  struct Points {
    Point2<double> at[kMaxPoints];
  };
  Points points_of(const State& x) const {
    Points p;
    for (int i = 0; i < num_points_; ++i)
      p.at[i] = model_.template body_point<double>(x, points_[i].body, points_[i].offset);
    return p;
  }
  /// How far barrier point i (at q, the vehicle at speed v) is inside its safety distance (plus the
  /// margin) of obstacle `ob` moved by t seconds [m]; <= 0: outside. The safety distance is the
  /// filter's at that speed, so a rollout that slows where the filter would slow is judged as it.
  double intrusion(const Point2<double>& q, int i, const Obstacle& ob, double t, double v) const {
    if (!ob.is_disc()) return safety_distance(i, ob, v) - signed_distance(ob, q, t);
    const double dx = q.x - (ob.x + ob.vx * t), dy = q.y - (ob.y + ob.vy * t);
    return safety_distance(i, ob, v) - std::sqrt(dx * dx + dy * dy);
  }
  /// Barrier point i's safety distance (plus the margin) from obstacle `ob` at speed v [m]: from a
  /// disc's centre, sqrt(D² + γ v²) (|p − o|² − D² >= γ v²), D = ρ + r + margin; from any other shape
  /// itself, the shape barrier's bound less r (shape_barrier.hpp, with S exact).
  double safety_distance(int i, const Obstacle& ob, double v) const {
    const double d = points_[i].clearance + ob.radius + settings_.margin;
    const double gamma = points_[i].speed_weight;
    if (!ob.is_disc()) return shape_safety_distance(d, gamma * v * v) - ob.radius;
    return gamma > 0.0 ? std::sqrt(d * d + gamma * v * v) : d;
  }

  /// Obstacles on both sides of the path whose safety distances at rest (plus the margins) overlap:
  /// a gap too narrow for the vehicle at any speed.
  bool squeezed(const Conflicts& c) const {
    return c.left > 0.0 && c.right > 0.0 && c.left + c.right >= 2.0 * settings_.margin;
  }

  /// Every barrier point of state x (at place s on the path) against every obstacle at time t from
  /// now; every conflicting obstacle is marked in `marks` (unless null).
  Conflicts conflicts(const State& x, double t, ObstacleView obstacles, double s, char* marks) const {
    Conflicts c;
    double px, py, h, v;
    rollout_.path().at(s, px, py, h, v);
    const Points q = points_of(x);
    for (int o = 0; o < obstacles.size(); ++o) {
      const Obstacle& ob = obstacles[o];
      if (!ob.is_valid()) continue;
      const double ox = ob.x + ob.vx * t, oy = ob.y + ob.vy * t;
      for (int i = 0; i < num_points_; ++i) {
        const double depth = intrusion(q.at[i], i, ob, t, x[Model::kV]);
        if (depth <= 0.0) continue;
        if (marks != nullptr && o < static_cast<int>(stretch_.size())) marks[o] = 1;
        if (depth > c.depth || c.deepest < 0) {
          c.depth = depth;
          c.deepest = o;
        }
        const double at_rest = intrusion(q.at[i], i, ob, t, 0.0);
        c.static_depth = std::max(c.static_depth, at_rest);
        double& side = std::cos(h) * (oy - py) - std::sin(h) * (ox - px) >= 0.0 ? c.left : c.right;
        side = std::max(side, at_rest);
      }
    }
    return c;
  }

  /// An offset towards the inside of a curve that reaches 0.35 of its radius there: the shifted path
  /// would cut the curve, and turn tighter than the filter's steering-limit barriers let the vehicle
  /// follow (past the centre it would turn the curve inside out).
  bool cuts_a_curve(const LateralOffset& d) const {
    const Path& path = rollout_.path().reference().path();
    for (double s = d.s0; s <= d.s3; s += 0.5)
      if (d.at(s) * path.curvature(s) > 0.35) return true;
    return false;
  }
  /// A state a detour must not reach (obstacles at time t from now): a barrier point within its
  /// safety distance plus the margin of an obstacle of the obstruction; `trigger_depth` inside that
  /// for an obstacle of a shallow conflict before the obstruction (deeper than the path itself goes
  /// there); inside the safety distance itself for any other (the filter's business, or the next
  /// check's).
  bool blocked(const State& x, double t, ObstacleView obstacles) const {
    const Points q = points_of(x);
    for (int o = 0; o < obstacles.size(); ++o) {
      const Obstacle& ob = obstacles[o];
      if (!ob.is_valid()) continue;
      double allowed = 0.0;  // the obstruction's own obstacles
      if (o >= static_cast<int>(stretch_.size()) || stretch_[o] == 0)
        allowed =
            o < static_cast<int>(shallow_.size()) && shallow_[o] != 0 ? settings_.trigger_depth : settings_.margin;
      for (int i = 0; i < num_points_; ++i)
        if (intrusion(q.at[i], i, ob, t, x[Model::kV]) > allowed) return true;
    }
    return false;
  }

  /// +1 when the obstacle is to the left of the path at arc length s, −1 to the right.
  double obstacle_side(const Obstacle& o, double s) const {
    double x, y, h, v;
    rollout_.path().at(s, x, y, h, v);
    return std::cos(h) * (o.y - y) - std::sin(h) * (o.x - x) >= 0.0 ? 1.0 : -1.0;
  }

  /// A cosine ramp of this length adds at most max_curvature to the path's: d'' = π² D / (2 L²).
  double ramp_length(double magnitude) const {
    return std::max(6.0, M_PI * std::sqrt(std::abs(magnitude) / (2.0 * settings_.max_curvature)));
  }

  /// The offset profile that is fully out 2 m before the first conflict and comes back once the
  /// trailer (its reach behind the tractor point) has passed the last one. Where there is no room
  /// for its ramp before the obstruction, the ramp starts now and is as long as the curvature limit
  /// asks, up to the obstruction's deepest point: a large offset need not be complete where the
  /// path's own conflict begins, only where the obstacle is (the rollout checks that it clears).
  LateralOffset offset_around(double offset, double s_now) const {
    const double ramp = ramp_length(offset);
    LateralOffset d;
    d.offset = offset;
    d.s1 = first_ - 2.0;
    d.s0 = d.s1 - ramp;
    // After the shallow conflicts: once the trailer (its reach behind the tractor point) is through.
    const double start = std::max(s_now + 0.5, passed_end_ + trailer_reach_ + 1.0);
    if (d.s0 < start) {
      d.s0 = start;
      d.s1 = std::max({d.s1, d.s0 + 0.5 * ramp, std::min(d.s0 + ramp, deepest_s_)});
    }
    d.s2 = std::max(d.s1, last_) + trailer_reach_ + 3.0;
    d.s3 = d.s2 + ramp;
    return d;
  }

  double psi_max() const { return RolloutLaw<Model>::psi_max(model_); }

  Model model_;
  DetourSettings settings_;
  Rollout<Model> rollout_;
  ClearancePoint points_[kMaxPoints];
  int num_points_ = 0;
  double trailer_reach_ = 0.0;
  RolloutSamples<Model> work_, best_;
  std::vector<Obstacle> moved_;
  std::vector<char> shallow_;   ///< an obstacle of a shallow conflict before the obstruction
  std::vector<char> stretch_;   ///< the obstacles of the stretch being measured; after check(), the obstruction's
  std::vector<Beside> beside_;  ///< where the path up to the obstruction passes each obstacle closest
  std::vector<std::pair<double, double>> intervals_;  ///< scratch of least_clearing_shift()
  std::vector<double> candidates_;                    ///< the signed offsets to try, in order
  int num_candidates_ = 0;
  double largest_offset_ = 0.0;
  double first_ = -1.0, last_ = -1.0, depth_ = 0.0, deepest_s_ = 0.0;
  double passed_end_ = -1.0;                   ///< where the last shallow conflict before the obstruction ends [m]
  double next_first_ = 0.0, next_last_ = 0.0;  ///< the next stretch of conflict after it [m]
  bool next_obstructs_ = false;                ///< ... and whether it obstructs the path too
  int first_obstacle_ = -1;
  double chosen_offset_ = 0.0;
  int candidates_tried_ = 0;
  int next_candidate_ = 0;
  mutable long rechecked_samples_ = 0;  // a cost counter, not state: still_clear() stays a const query
  double side_ = 1.0;
};

}  // namespace mcbf
