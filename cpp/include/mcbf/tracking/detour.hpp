#pragma once
// Getting past: a local detour when the path ahead is obstructed.
//
// The safety filter only ever deflects the nominal input. Near an obstacle that is what it is for: a
// path that grazes a safety distance is handled by the filter pushing the vehicle out a little. But
// if the reference runs through an obstacle (or between two that leave no room), the MPC keeps
// pulling the vehicle back into it and the two fight until the vehicle stops. The detour planner
// looks ahead: it drives the model along the path (rollout.hpp) among the obstacles and measures how
// deep a barrier point would get into its safety distance (clearance ρ + obstacle radius + a margin).
// The path is obstructed when that depth reaches `trigger_depth` (more than the filter should fix by
// deflection), or when obstacles on both sides of the path conflict at once (a gap too narrow to be
// deflected through). Then it tries the path shifted sideways around the conflict and back, by
// increasing offsets on both sides (the side away from the first obstacle first; never so far to the
// inside of a curve that it cuts the curve), each checked by the same forward simulation: every
// barrier point clear of every obstacle (moving ones moved at their velocity), the articulation
// within its limit, every state accepted by the caller's check (the controller's: inside every level
// set of the safety filter's barriers, so that the filter has nothing to correct and does not push
// the vehicle to the other side), the vehicle back on the path at the end. The first candidate that passes is the
// detour; the MPC then tracks its samples (a trajectory of the model) until it has rejoined the
// path. Where no candidate passes, the planner says so and the vehicle stays on its path: the filter
// stops it and the controller reports `blocked`. A detour only moves forward along the path, so
// nothing loops.
//
// Work: a check is one rollout over `lookahead` metres, once per `check_period`; once the path is
// found obstructed, the candidates (at most 2·|offsets| rollouts) are spread over the control steps
// that follow, `candidates_per_step` at a time, each from the vehicle as it is then. Storage is
// sized at construction; nothing allocates afterwards.

#include <algorithm>
#include <cmath>
#include <vector>

#include "mcbf/model/body.hpp"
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
  static constexpr int kMaxPoints = 8;

  DetourPlanner(const Model& model, const Reference<Model>& reference, const std::vector<ClearancePoint>& points,
                const DetourSettings& settings, int max_obstacles = kObstacleCapacity)
      : model_(model), settings_(settings), rollout_(model, reference, settings.rollout), moved_(max_obstacles) {
    num_points_ = std::min<int>(static_cast<int>(points.size()), kMaxPoints);
    for (int i = 0; i < num_points_; ++i) points_[i] = points[i];
    // Samples for the longest detour: the lookahead, two ramps of the largest offset and the rejoin,
    // at the slowest sane speed of 1 m/s (more is cut short, and then not accepted).
    double largest = 0.0;
    for (double d : settings.offsets) largest = std::max(largest, std::abs(d));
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
    // The path as it is: where is the first conflict, where the last (within the lookahead)?
    first_ = last_ = -1.0;
    first_obstacle_ = -1;
    depth_ = 0.0;
    bool squeezed = false;
    const double s_end = std::min(p.arc_length + settings_.lookahead, rollout_.path().length());
    rollout_.run(x, u, LateralOffset{}, s_end, work_, [&](int k, double t, const State& xs) {
      const Conflicts c = conflicts(xs, t, obstacles, work_.path_s[k]);
      if (c.deepest >= 0) {
        if (first_ < 0) {
          first_ = work_.path_s[k];
          first_obstacle_ = c.deepest;
        }
        last_ = work_.path_s[k];
        depth_ = std::max(depth_, c.depth);
        squeezed = squeezed || (c.left && c.right);
      }
      return true;
    }, &p);
    if (first_ < 0 || (depth_ < settings_.trigger_depth && !squeezed)) return DetourOutcome::kClear;
    side_ = obstacle_side(obstacles[first_obstacle_], first_);
    return DetourOutcome::kSearching;
  }

  /// After check() said kSearching: tries at most `budget` more candidates from the vehicle as it is
  /// now (state x, input u, place p) — each offset, the side away from the first conflicting obstacle
  /// first. kDetour: found (detour()); kNoDetour: none passed; kSearching: candidates remain. `accept(x,
  /// obstacles)` (the obstacles moved to the state's time) must hold on every state of a candidate.
  template <class Accept>
  DetourOutcome try_candidates(const State& x, const Input& u, const PathLocation& p, ObstacleView obstacles,
                               Accept&& accept, int budget) {
    const int total = 2 * static_cast<int>(settings_.offsets.size());
    for (; next_candidate_ < total && budget > 0; ++next_candidate_) {
      const double magnitude = std::abs(settings_.offsets[next_candidate_ / 2]);
      const double sign = (next_candidate_ % 2 == 0) ? -side_ : side_;
      const LateralOffset d = offset_around(sign * magnitude, p.arc_length);
      if (d.s1 <= p.arc_length || cuts_a_curve(d)) continue;  // no room left, or it would cut a curve
      --budget;
      ++candidates_tried_;
      const double end = std::min(d.s3 + settings_.rejoin, rollout_.path().length());
      const bool passed = rollout_.run(x, u, d, end, work_, [&](int /*k*/, double t, const State& xs) {
        int j = -1;
        return !conflict(xs, t, obstacles, j) && std::abs(xs[Model::kPsi]) <= 0.98 * psi_max() &&
               (!settings_.level_sets || accept(xs, moved(obstacles, t)));
      }, &p);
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
      int j = -1;
      if (conflict(detour.states[k], k * detour.dt - elapsed, obstacles, j)) return false;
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
  int candidates_tried() const { return candidates_tried_; }
  /// The first conflict of the last check: the obstacle's index (-1: none), the path's arc length,
  /// and the deepest intrusion into a safety distance [m].
  int conflict_obstacle() const { return first_obstacle_; }
  double conflict_arc_length() const { return first_; }
  double conflict_depth() const { return depth_; }

 private:
  struct Conflicts {
    int deepest = -1;    ///< the obstacle of the deepest conflict (-1: none)
    double depth = 0.0;  ///< how far inside its safety distance (plus margin) [m]
    bool left = false, right = false;  ///< conflicting obstacles on each side of the path
  };

  /// How far barrier point i of state x is inside its safety distance (plus the margin) of obstacle
  /// `ob` moved by t seconds [m]; <= 0: outside.
  double intrusion(const State& x, int i, const Obstacle& ob, double t) const {
    const Point2<double> q = model_.template body_point<double>(x, points_[i].body, points_[i].offset);
    return points_[i].clearance + ob.radius + settings_.margin - std::hypot(q.x - (ob.x + ob.vx * t), q.y - (ob.y + ob.vy * t));
  }

  /// Every barrier point of state x (at place s on the path) against every obstacle at time t from now.
  Conflicts conflicts(const State& x, double t, ObstacleView obstacles, double s) const {
    Conflicts c;
    double px, py, h, v;
    rollout_.path().at(s, px, py, h, v);
    for (int o = 0; o < obstacles.size(); ++o) {
      const Obstacle& ob = obstacles[o];
      if (!ob.is_valid()) continue;
      const double ox = ob.x + ob.vx * t, oy = ob.y + ob.vy * t;
      for (int i = 0; i < num_points_; ++i) {
        const double depth = intrusion(x, i, ob, t);
        if (depth <= 0.0) continue;
        if (depth > c.depth || c.deepest < 0) {
          c.depth = depth;
          c.deepest = o;
        }
        const bool left = std::cos(h) * (oy - py) - std::sin(h) * (ox - px) >= 0.0;
        if (left) c.left = true;
        else c.right = true;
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
  /// A barrier point of state x within its safety distance (plus the margin) of an obstacle at time t
  /// from now; j receives the obstacle.
  bool conflict(const State& x, double t, ObstacleView obstacles, int& j) const {
    for (int o = 0; o < obstacles.size(); ++o) {
      const Obstacle& ob = obstacles[o];
      if (!ob.is_valid()) continue;
      for (int i = 0; i < num_points_; ++i) {
        if (intrusion(x, i, ob, t) > 0.0) {
          j = o;
          return true;
        }
      }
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
  /// trailer (its reach behind the tractor point) has passed the last one.
  LateralOffset offset_around(double offset, double s_now) const {
    const double ramp = ramp_length(offset);
    LateralOffset d;
    d.offset = offset;
    d.s1 = first_ - 2.0;
    d.s0 = d.s1 - ramp;
    if (d.s0 < s_now + 0.5) {  // no room before it: start now, with the ramp as long as it can be
      d.s0 = s_now + 0.5;
      d.s1 = std::max(d.s1, d.s0 + 0.5 * ramp);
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
  double first_ = -1.0, last_ = -1.0, depth_ = 0.0;
  int first_obstacle_ = -1;
  double chosen_offset_ = 0.0;
  int candidates_tried_ = 0;
  int next_candidate_ = 0;
  double side_ = 1.0;
};

}  // namespace mcbf
