#pragma once
// The committed plan: the last trajectory the backup check verified and the filter applied.
//
// A trajectory verified at step k (its input held for one period, then a backup manoeuvre to a stop)
// is a plan for every later step: in an exact world the state one period on is the trajectory's next
// period end, and the manoeuvre's input there is the one the check already integrated from it, so
// applying it keeps the vehicle on a verified trajectory. Invariance follows by induction whatever
// the QP answers, and without integrating anything: the filter only has to know that the plan still
// describes the world. It does while
//   - the estimate is where the plan expects the vehicle, within what the declared uncertainty lets
//     two estimates of the same state differ by, and what the declared wheelbase intervals change of
//     the plan's turning since it was verified (the plan's tube: twice each declared bound; the
//     headings' relative error times how far the plan has turned; the position's, the heading errors'
//     swing over the distance it has travelled), and
//   - the obstacles are those the plan was verified against, each where its reported motion has taken
//     it, within twice its declared position and radius error.
// A plan that has stopped stays valid at rest among static obstacles: a stopped vehicle is safe from
// them forever, whatever the estimate jitters within its bounds. A moving obstacle the plan was checked
// against only until the stop: once stopped, the plan no longer speaks for it (the filter checks again).
// Fixed storage: the states at the verified trajectory's period ends (kCapacity of them; a plan
// longer than that is valid only as far as it was kept) and the obstacles it was verified against.

#include <algorithm>
#include <cmath>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/model/obstacle.hpp"

namespace mcbf {

template <class Model, int MaxObstacles>
class CommittedPlan {
 public:
  using State = typename Model::State;
  static constexpr int kCapacity = 128;  ///< period ends kept (a 0.2 s period: 25.6 s of manoeuvre)

  /// Where verify() writes the trajectory's period ends (kCapacity + 1 states, the first the start).
  State* record() { return states_; }

  /// Adopts the trajectory just recorded: `count` period ends (states_[0] the start), `stopped` whether
  /// the last of them is the stop the check verified, `m` its manoeuvre, `obstacles` what it was
  /// verified against (caller indices `index`).
  void commit(int count, bool stopped, BackupManoeuvre m, const Obstacle* obstacles, const int* index, int n) {
    length_ = std::clamp(count, 0, kCapacity + 1);
    stopped_ = stopped && count <= kCapacity + 1;
    manoeuvre_ = m;
    age_ = 0;
    num_obstacles_ = std::min(n, MaxObstacles);
    moving_ = false;
    for (int k = 0; k < num_obstacles_; ++k) {
      obstacles_[k] = obstacles[k];
      index_[k] = index[k];
      moving_ |= obstacles[k].speed_bound() > 0.0;
    }
    travel_[0] = turn_[0] = fold_[0] = 0.0;
    for (int j = 1; j < length_; ++j) {
      const State& a = states_[j - 1];
      const State& b = states_[j];
      travel_[j] = travel_[j - 1] + std::hypot(b[Model::kX1] - a[Model::kX1], b[Model::kY1] - a[Model::kY1]);
      turn_[j] = turn_[j - 1] + std::abs(std::remainder(b[Model::kTheta] - a[Model::kTheta], 2.0 * M_PI));
      fold_[j] = fold_[j - 1] + std::abs(b[Model::kPsi] - a[Model::kPsi]);
    }
    valid_ = length_ >= 2;
  }

  void clear() { valid_ = false; }
  bool valid() const { return valid_; }
  BackupManoeuvre manoeuvre() const { return manoeuvre_; }
  /// Control periods since the plan was verified.
  int age() const { return age_; }
  /// One control period on.
  void advance() { ++age_; }

  /// Whether the plan still describes the world at the estimate x among the obstacles of this step
  /// (caller indices `index`), with the declared uncertainty `u` and the control `period`.
  bool holds(const Model& model, const State& x, const Obstacle* obstacles, const int* index, int n,
             const DeclaredUncertainty& u, double period) const {
    if (!valid_ || !x.allFinite()) return false;
    const bool at_rest = age_ >= length_ - 1;
    if (at_rest && !stopped_) return false;  // kept only in part: beyond what was kept it is unknown
    if (at_rest && moving_) return false;    // checked against the moving obstacles only until the stop
    const int j = std::min(age_, length_ - 1);
    const State& e = states_[j];
    constexpr double kRounding = 1e-6;
    // The heading turns at v tanδ1 / l1, the articulation at terms in 1/l1 and 1/l2: a wheelbase off by
    // a relative ε turns them by ε more or less of what the plan has turned.
    const auto& p = model.params();
    const double e1 = relative_error(p.l1, u.l1_low, u.l1_high), e2 = relative_error(p.l2, u.l2_low, u.l2_high);
    // Each input switch since the plan was verified may have acted up to the declared delay early.
    DelayDrift drift;
    if (u.total_delay() > 0.0) {
      drift = delay_drift(model, u.total_delay(), period, std::abs(e[Model::kV]) + 2.0 * u.speed);
      const double n = kSlack * std::max(age_, 1);
      drift.speed *= n, drift.accel *= n, drift.steer1 *= n, drift.steer2 *= n;
      drift.heading *= n, drift.articulation *= n, drift.position *= n;
    }
    const double heading = 2.0 * u.heading + kSlack * e1 * turn_[j] + drift.heading;
    const double articulation = 2.0 * u.articulation + kSlack * (e1 + e2) * (turn_[j] + fold_[j]) + drift.articulation;
    // After its last state the stop still travels what the check added to that sample's margin, and
    // turns by what the steering allows over that (the body's turn factor per unit length).
    const double rest_travel = at_rest ? std::abs(stop_travel(model, e, period, u.speed)) : 0.0;
    const double rest_turn =
        rest_travel * kSlack *
        (std::tan(p.limits.delta1_max) / p.l1 * (1.0 + e1) + trailer_turn_factor(model) / p.l2 * (1.0 + e2));
    const double swing = std::min(heading, M_PI) * travel_[j];
    const double position = 2.0 * u.position + swing + rest_travel + drift.position + kRounding;
    if (!(std::hypot(x[Model::kX1] - e[Model::kX1], x[Model::kY1] - e[Model::kY1]) <= position)) return false;
    for (int i = 0; i < Model::kNx; ++i) {
      if (i == Model::kX1 || i == Model::kY1) continue;
      double bound = kRounding * (1.0 + std::abs(e[i]));
      if (i == Model::kTheta) bound += heading + rest_turn;
      if (i == Model::kPsi) bound += articulation + 2.0 * rest_turn;
      if (i == Model::kV) bound += 2.0 * u.speed + drift.speed;
      if constexpr (Model::kNu == 3) {
        if (i == Model::kA) bound += drift.accel;
        if (i == Model::kDelta1) bound += drift.steer1;
        if (i == Model::kDelta2) bound += drift.steer2;
      }
      double d = x[i] - e[i];
      // At rest the manoeuvre still lands its braking and steering: v, a and the steering angles settle
      // toward zero from the plan's last state (their values are then bounded by it, not equal to it).
      if (at_rest && i != Model::kTheta && i != Model::kPsi)
        d = std::abs(x[i]) - std::max(std::abs(e[i]), at_rest_bound(model, e, i));
      if (i == Model::kTheta || i == Model::kPsi) d = std::remainder(d, 2.0 * M_PI);
      if (!((at_rest && i != Model::kTheta && i != Model::kPsi ? d : std::abs(d)) <= bound)) return false;
    }
    return same_obstacles(obstacles, index, n, u, age_ * period);
  }

 private:
  static constexpr double kSlack = 1.25;  ///< the wheelbases' terms are first order: room for the rest

  /// How large |state i| may become at rest, from the plan's last state e: the MSTTR's braking may
  /// raise its deceleration within its bound, and an acceleration it starts from carries v up by
  /// a² / (2 J_max) before the jerk turns it.
  static double at_rest_bound(const Model& model, const State& e, int i) {
    if constexpr (Model::kNu == 3) {
      const auto& l = model.params().limits;
      if (i == Model::kA) return l.a_max;
      const double a = e[Model::kV] >= 0.0 ? e[Model::kA] : -e[Model::kA];
      if (i == Model::kV && a > 0.0) return std::abs(e[Model::kV]) + a * a / (2.0 * l.jerk_max);
    }
    return 0.0;
  }

  /// max |l / l' − 1| over the declared interval [low, high] of a wheelbase l (0 when none is declared).
  static double relative_error(double l, double low, double high) {
    double lo, hi;
    uncertainty_detail::interval(l, low, high, lo, hi);
    return std::max(l / lo - 1.0, 1.0 - l / hi);
  }

  /// The obstacles of this step are the plan's, each moved by its reported motion over `elapsed`.
  bool same_obstacles(const Obstacle* obstacles, const int* index, int n, const DeclaredUncertainty& u,
                      double elapsed) const {
    if (n != num_obstacles_) return false;
    constexpr double kRounding = 1e-6;
    for (int k = 0; k < n; ++k) {
      const Obstacle& was = obstacles_[k];
      const Obstacle& now = obstacles[k];
      const double position = 2.0 * obstacle_position_error(was, u) + kRounding;
      const double radius = 2.0 * obstacle_radius_error(was, u) + kRounding;
      if (!(now.position_error == was.position_error && now.radius_error == was.radius_error)) return false;
      if (index[k] != index_[k] || now.kind != was.kind || now.num_vertices != was.num_vertices) return false;
      if (!(std::hypot(now.x - (was.x + was.vx * elapsed), now.y - (was.y + was.vy * elapsed)) <= position))
        return false;
      if (!(std::abs(now.radius - was.radius) <= radius)) return false;
      if (!(std::abs(now.vx - was.vx) <= kRounding && std::abs(now.vy - was.vy) <= kRounding &&
            std::abs(now.yaw_rate - was.yaw_rate) <= kRounding))
        return false;
      if (!(std::abs(std::remainder(now.heading - (was.heading + was.yaw_rate * elapsed), 2.0 * M_PI)) <= kRounding))
        return false;
      if (!now.is_disc())
        for (int v = 0; v < now.num_vertices; ++v)
          if (!(std::abs(now.vertices[v].x - was.vertices[v].x) <= kRounding &&
                std::abs(now.vertices[v].y - was.vertices[v].y) <= kRounding))
            return false;
    }
    return true;
  }

  State states_[kCapacity + 1];
  double travel_[kCapacity + 1] = {};  ///< the tractor axle's path length from the start to each period end
  double turn_[kCapacity + 1] = {};    ///< ... the heading's total variation
  double fold_[kCapacity + 1] = {};    ///< ... the articulation's
  int length_ = 0;
  bool stopped_ = false;
  bool moving_ = false;  ///< some obstacle it was verified against moves
  bool valid_ = false;
  int age_ = 0;
  BackupManoeuvre manoeuvre_ = BackupManoeuvre::kHoldSteering;
  Obstacle obstacles_[MaxObstacles];
  int index_[MaxObstacles] = {};
  int num_obstacles_ = 0;
};

}  // namespace mcbf
