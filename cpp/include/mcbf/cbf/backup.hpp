#pragma once
// The backup check: is an input safe to apply, knowing what the bounded inputs can still do after it?
//
// The high-order barriers' rows see an obstacle only through h and its derivatives at this instant;
// within the input bounds they can become infeasible (the QP needs its slack), and a slack step is the
// promise suspended. The backup check closes that gap by construction. An input w is *verified* at x
// when the trajectory
//     w held for one filter period, then the backup manoeuvre (fail_safe.hpp: brake to a stop,
//     steering held, every input within its bound) held period by period until the vehicle stops,
// integrated by RK4 at the plant's sub-step, keeps every covering point at its clearance from every
// obstacle (each moving at its reported velocity) and every limited state within its limit, at every
// sub-step and in between (each sample's margin covers what the point and the obstacle can travel to
// the next one).
//
// Invariance: if w is verified at x_k, the state one period later is x_{k+1} = Φ_T(x_k, w), and the
// backup manoeuvre from x_{k+1} is exactly the tail of the trajectory already checked, so the backup
// input is verified at x_{k+1}. Some verified input therefore exists at every step once one has been
// applied (the set of states whose backup is verified is controlled-invariant under the input bounds),
// and the filter never has to apply an unverified one. A stopped vehicle is safe from static obstacles
// forever; a moving obstacle that reaches a stopped vehicle strikes it (the judge counts that apart).
//
// The check ends once |v| <= stop_speed; what the backup's braking still travels then (stop_travel(),
// exact: the braking is the fail-safe's stop, a fixed law of v and a) is added to the final sample's margin. Fixed-size
// work, no allocation: at most horizon / substep RK4 steps, each with points × obstacles distances (an obstacle is
// skipped while it cannot have come closer than its last distance).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "mcbf/cbf/backup_settings.hpp"
#include "mcbf/cbf/fail_safe.hpp"
#include "mcbf/cbf/shape_barrier.hpp"
#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/obstacle.hpp"

namespace mcbf {

/// What the check found first on the trajectory it rejected.
enum class BackupViolation : int {
  kNone = 0,    ///< the trajectory is verified
  kObstacle,    ///< a covering point came within its clearance of an obstacle
  kStateLimit,  ///< a limited state left its limit
  kNotStopped,  ///< the manoeuvre had not stopped within the horizon
  kNonFinite,   ///< the integration left the finite numbers
  kReversal,    ///< v changed sign: the vehicle would roll back (or on) past rest
};

inline const char* to_string(BackupViolation v) {
  switch (v) {
    case BackupViolation::kNone: return "none";
    case BackupViolation::kObstacle: return "obstacle";
    case BackupViolation::kStateLimit: return "state_limit";
    case BackupViolation::kNotStopped: return "not_stopped";
    case BackupViolation::kNonFinite: return "non_finite";
    case BackupViolation::kReversal: return "reversal";
  }
  return "unknown";
}

/// The backup manoeuvres. Each brakes to a stop by the fail-safe's law (fail_safe.hpp) and steers its
/// own way: holding the steering, or straightening it. One alone cannot serve every state: holding
/// the steering through a tight turn drives the articulation past its limit, where straightening
/// relieves it; straightening out of a turn cuts across what the held turn keeps clear of.
/// (Manoeuvres that turn harder would verify more, and swerve: a vehicle that swerves around what its
/// nominal tracker does not know of runs away from its path, which is worse than stopping.)
enum class BackupManoeuvre : int { kHoldSteering = 0, kStraighten };
constexpr int kNumBackupManoeuvres = 2;

inline BackupManoeuvre other_manoeuvre(BackupManoeuvre m) {
  return m == BackupManoeuvre::kHoldSteering ? BackupManoeuvre::kStraighten : BackupManoeuvre::kHoldSteering;
}

inline const char* to_string(BackupManoeuvre m) {
  switch (m) {
    case BackupManoeuvre::kHoldSteering: return "hold_steering";
    case BackupManoeuvre::kStraighten: return "straighten";
  }
  return "unknown";
}

/// The verdict on one trajectory.
struct BackupVerdict {
  BackupViolation violation = BackupViolation::kNone;
  double time = 0.0;  ///< [s] of the violation (or of the stop when verified)
  int point = -1;     ///< covering point (kObstacle) or state index (kStateLimit)
  int obstacle = -1;  ///< caller's obstacle index (kObstacle)
  /// Least obstacle margin met [m]: distance minus clearance, radius and the inter-sample allowance
  /// (infinity without obstacles); negative on a kObstacle violation.
  double min_margin = std::numeric_limits<double>::infinity();
  int substeps = 0;  ///< RK4 steps taken (over every manoeuvre tried)
  int periods = 0;   ///< filter periods integrated (of the last manoeuvre tried)
  /// The manoeuvre that verified the trajectory (or the first one tried, when none did).
  BackupManoeuvre manoeuvre = BackupManoeuvre::kHoldSteering;
  bool safe() const { return violation == BackupViolation::kNone; }
};

/// How far v may cross zero in a verified trajectory [m/s]: rounding only (the braking lands exactly).
constexpr double kReversalTolerance = 1e-6;

/// Rate gain toward straight steering [1/s] (k T <= 1 at T = 0.2 s: no overshoot when held per period).
constexpr double kBackupSteerGain = 2.5;

/// The distance the backup's braking still travels from x (along v), for inputs held over `period`:
/// the jerk-limited stop's for the MSTTR (stop_law.hpp, exact), v T / 2 per period's deadbeat end for the
/// SSTTR (full braking above a_max T, then a = −v / T).
/// With a declared speed error the MSTTR brakes by the proportional law (fail_safe.hpp): its lag
/// τ ȧ + a = −k v integrates to D = (v + τ a) / k (dD/dt = −v exactly, so D never grows), doubled for
/// the loop's small overshoot (its poles are complex).
template <class Model>
double stop_travel(const Model& model, const typename Model::State& x, double period, double speed_error = 0.0) {
  const double v = x[Model::kV];
  if constexpr (Model::kNu == 3) {
    if (speed_error > 0.0) {
      const double k = model.params().limits.a_max / kNoisyBrakeSpeed;
      return (v >= 0.0 ? 1.0 : -1.0) * 2.0 *
             std::max(0.0, (v >= 0.0 ? 1.0 : -1.0) * (v + kNoisyAccelTimeConstant * x[Model::kA])) / k;
    }
    return stop_distance(v, x[Model::kA], stop_limits(model, period));
  }
  const double a_max = model.params().limits.a_max, s = std::abs(v);
  const double reach = a_max * period;  // the deadbeat period's speed
  const double full = s > reach ? (s * s - reach * reach) / (2.0 * a_max) : 0.0;
  return (v >= 0.0 ? 1.0 : -1.0) * (full + 0.5 * std::min(s, reach) * period);
}

/// The input of manoeuvre m at x, `u_last` being the input applied over the period before (the SSTTR
/// steers from its last angle, within ω1_max · period), `period` the filter's.
template <class Model>
typename Model::Input backup_input(const Model& model, const typename Model::State& x,
                                   const typename Model::Input& u_last, BackupManoeuvre m, double period,
                                   double speed_error = 0.0) {
  typename Model::Input u = fail_safe_input(model, &x, u_last, period, speed_error);  // brakes; steering held
  if constexpr (Model::kNu == 2)  // the SSTTR's manoeuvres brake deadbeat whatever the speed error
    u[Model::kAccel] = ssttr_stop_accel(x[Model::kV], model.params().limits.a_max, period);
  if (m == BackupManoeuvre::kHoldSteering) return u;
  const auto& l = model.params().limits;
  const double target = 0.0;
  if constexpr (Model::kNu == 3) {  // the MSTTR: steering rates; the trailer's steering straightens
    u[Model::kOmega1] = std::clamp(kBackupSteerGain * (target - x[Model::kDelta1]), -l.omega1_max, l.omega1_max);
    u[Model::kOmega2] = std::clamp(kBackupSteerGain * (0.0 - x[Model::kDelta2]), -l.omega2_max, l.omega2_max);
  } else {  // the SSTTR: the steering angle itself
    const double last = u[Model::kDelta1];
    const double reach = std::min(l.omega1_max * period, kBackupSteerGain * period * std::abs(target - last));
    u[Model::kDelta1] = std::clamp(last + std::clamp(target - last, -reach, reach), -l.delta1_max, l.delta1_max);
  }
  return u;
}

/// The check, for up to MaxPoints covering points and MaxObstacles obstacles. prepare() once per step
/// with the obstacles and each point's clearance against each, verify() per candidate input.
template <class Model, int MaxPoints, int MaxObstacles>
class BackupCheck {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  static constexpr int kMaxLimits = Model::kNx;

  BackupCheck() = default;
  BackupCheck(const Model& model, const BackupSettings& settings) { configure(model, settings); }

  void configure(const Model& model, const BackupSettings& settings) {
    model_ = model;
    settings_ = settings;
    per_period_ = std::max(1, substep_count(settings.period, settings.substep));
    max_periods_ = std::max(1, static_cast<int>(std::ceil(settings.horizon / settings.period - 1e-9)));
    num_points_ = 0;
    num_limits_ = 0;
    max_travel_factor_ = 1.0;
  }

  const BackupSettings& settings() const { return settings_; }

  /// The declared bound on the speed estimate's error [m/s]: v may cross zero by this much before the
  /// trajectory counts as a reversal (an estimate cannot tell a reversal within its own error), a
  /// vehicle counts as rolling back only beyond it, and the MSTTR brakes by the proportional law.
  void set_speed_error(double bound) { speed_error_ = std::max(0.0, bound); }

  /// A covering point (index order = the filter's points).
  void add_point(Body body, double offset) {
    if (num_points_ >= MaxPoints) return;
    // What the point travels per metre of the tractor's travel, bounded over the steering limits: the
    // stop's remaining distance is the tractor axle's, and a point off it swings farther in a turn.
    const double factor = point_speed_factor(model_, body, offset, DeclaredUncertainty{});
    points_[num_points_++] = PointRef{body, offset, factor};
    max_travel_factor_ = std::max(max_travel_factor_, factor);
  }
  /// |x_index| <= limit along the trajectory.
  void add_limit(int index, double limit) {
    for (int i = 0; i < num_limits_; ++i)
      if (limits_[i].index == index) {
        limits_[i].limit = std::min(limits_[i].limit, limit);
        return;
      }
    if (num_limits_ < kMaxLimits) limits_[num_limits_++] = LimitRef{index, limit};
  }

  /// The obstacles of this step (`index[k]` names obstacle k to the caller) and the distance each point
  /// keeps from each obstacle: clearance[p * MaxObstacles + k].
  void prepare(const Obstacle* obstacles, const int* index, int count, const double* clearance) {
    num_obstacles_ = std::min(count, MaxObstacles);
    for (int k = 0; k < num_obstacles_; ++k) {
      obstacles_[k] = obstacles[k];
      index_[k] = index[k];
      // A disc is measured from its centre, so its radius is kept too; any other shape exactly (its
      // frame's rotation taken once when it does not turn: the check measures it thousands of times).
      speed_[k] = obstacles[k].speed_bound();
      turning_[k] = obstacles[k].yaw_rate != 0.0;
      cos_[k] = std::cos(obstacles[k].heading);
      sin_[k] = std::sin(obstacles[k].heading);
      const Obstacle& o = obstacles[k];
      for (int p = 0; p < num_points_; ++p) {
        const double c = clearance[p * MaxObstacles + k];
        // A shape's barrier holds the point D = ρ + r from its core by the smooth bound S, which is below
        // the exact distance d: the check keeps d far enough that S >= D follows (shape_barrier.hpp), so
        // that a stop it verifies leaves the barrier's set as well as the shape. Kept by the exact d alone,
        // the vehicle could stop where the barrier is already negative (at a gate too narrow to pass,
        // every step after that was relaxed).
        keep_[p][k] = o.is_disc() ? c + o.radius : distance_keeping_smooth_bound(c + o.radius) - o.radius;
      }
    }
  }

  /// Verdict on applying u (physical) at x for one period, then a backup manoeuvre: verified when some
  /// manoeuvre keeps the trajectory safe. The last manoeuvre that verified one is tried first.
  BackupVerdict verify(const State& x, const Input& u) {
    BackupVerdict first;
    int substeps = 0;
    for (int i = 0; i < kNumBackupManoeuvres; ++i) {
      const auto m = static_cast<BackupManoeuvre>((static_cast<int>(preferred_) + i) % kNumBackupManoeuvres);
      BackupVerdict v = verify(x, u, m);
      substeps += v.substeps;
      if (v.safe()) {
        preferred_ = m;
        v.substeps = substeps;
        return v;
      }
      if (i == 0) first = v;
    }
    first.substeps = substeps;
    return first;
  }

  /// The manoeuvre tried first by verify(x, u): the last that verified a trajectory.
  BackupManoeuvre preferred() const { return preferred_; }
  /// Makes m the one tried first.
  void prefer(BackupManoeuvre m) { preferred_ = m; }

  /// Verdict on applying u (physical) at x for one period, then manoeuvre m. With `record`, the state at
  /// every period end is written there (record[0] = x, record[j] after j periods; `capacity` + 1 of them
  /// at most): the trajectory a committed plan follows (committed_plan.hpp).
  BackupVerdict verify(const State& x, const Input& u, BackupManoeuvre m, State* record = nullptr, int capacity = 0) {
    BackupVerdict out;
    out.manoeuvre = m;
    if (!x.allFinite() || !u.allFinite()) {
      out.violation = BackupViolation::kNonFinite;
      return out;
    }
    State xs = x;
    Input held = u;
    double t = 0.0;
    // The direction of travel: v may fall to zero, never past it. From rest, forward (no reference
    // backs up); a vehicle already rolling back (|v| above the tolerance) may only stop.
    const double reversal = kReversalTolerance + speed_error_;
    const double direction = x[Model::kV] < -reversal ? -1.0 : 1.0;
    // Skipping: obstacle k cannot be within reach while the travel since its last distance was taken
    // is below that distance (the fastest point's path length plus the obstacle's own travel).
    double travel = 0.0;  // path length of the farthest-travelling point so far
    double skip_until[MaxObstacles];
    Point2<double> prev[MaxPoints];
    double chord[MaxPoints];  // how far each point moved over the last step (the chord of its arc)
    points_of(xs, prev);
    for (int p = 0; p < num_points_; ++p) chord[p] = 0.0;
    for (int k = 0; k < num_obstacles_; ++k) skip_until[k] = -1.0;
    if (!check_sample(xs, chord, prev, t, 0.0, 0.0, 0.0, travel, skip_until, out)) return out;
    const double h = settings_.period / per_period_;
    if (record != nullptr) record[0] = x;
    for (int period = 0; period < max_periods_; ++period) {
      out.periods = period + 1;
      if (period > 0) held = backup_input(model_, xs, held, m, settings_.period, speed_error_);
      // Steering held over the period (the backup's usual case): its factors once, not at every stage.
      const bool held_steering = Model::holds_steering(held);
      const typename Model::Steering steering = held_steering ? model_.steering(xs, held) : typename Model::Steering{};
      for (int i = 0; i < per_period_; ++i) {
        const State next =
            held_steering ? rk4_step_held_steering(model_, xs, held, h, steering) : rk4_step(model_, xs, held, h);
        ++out.substeps;
        t += h;
        if (!next.allFinite()) {
          out.violation = BackupViolation::kNonFinite;
          out.time = t;
          return out;
        }
        if (direction * next[Model::kV] < -reversal) {
          out.violation = BackupViolation::kReversal;
          out.point = Model::kV;
          out.time = t;
          return out;
        }
        Point2<double> now[MaxPoints];
        points_of(next, now);
        double step = 0.0;
        for (int p = 0; p < num_points_; ++p) {
          chord[p] = distance(now[p].x - prev[p].x, now[p].y - prev[p].y);
          step = std::max(step, chord[p]);
        }
        travel += step;
        xs = next;
        if (record != nullptr && i + 1 == per_period_ && period < capacity) record[period + 1] = xs;
        // Stopped: at the first period's end with |v| <= stop_speed. Period ends only, so that the check
        // from the state one period later ends at the very same sample (the invariance argument).
        const bool stopped = i + 1 == per_period_ && std::abs(xs[Model::kV]) <= settings_.stop_speed;
        if (!check_sample(xs, chord, now, t, h, step, stopped ? stop_travel(xs) : 0.0, travel, skip_until, out))
          return out;
        if (stopped &&
            !tail_within_limits(xs, backup_input(model_, xs, held, m, settings_.period, speed_error_), out)) {
          out.time = t;
          return out;
        }
        if (stopped && speed_error_ == 0.0 && tail_reverses(xs)) {  // below stop_speed, past landing at rest
          out.violation = BackupViolation::kReversal;
          out.point = Model::kV;
          out.time = t;
          return out;
        }
        for (int p = 0; p < num_points_; ++p) prev[p] = now[p];
        if (stopped) {
          out.time = t;
          preferred_ = m;
          return out;
        }
      }
    }
    out.violation = BackupViolation::kNotStopped;
    out.time = t;
    return out;
  }

 private:
  struct PointRef {
    Body body = Body::kTractor;
    double offset = 0.0;
    double travel_factor = 1.0;  ///< the point's travel per unit of the tractor axle's (at most)
  };
  struct LimitRef {
    int index = 0;
    double limit = 0.0;
  };

  /// What the backup still travels from a state it counts as stopped (its braking is deterministic:
  /// the check from the next state ends at the same sample with the same distance).
  double stop_travel(const State& xs) const {
    return std::abs(mcbf::stop_travel(model_, xs, settings_.period, speed_error_));
  }

  /// Whether the braking from a state it counts as stopped still crosses v = 0: the MSTTR's when no stop
  /// without reversing is left (its deceleration too large for what speed remains); the SSTTR's
  /// deadbeat braking never does.
  bool tail_reverses(const State& xs) const {
    if constexpr (Model::kNu == 3)
      return !stops_without_reversing(xs[Model::kV], xs[Model::kA], stop_limits(model_, settings_.period));
    return false;
  }

  /// After the stop: a limited state that moves with the vehicle (ψ: its rate is proportional to v)
  /// moves by at most |ẋ_i / v| times what the vehicle still travels; the others (v, a, δ under the
  /// backup) settle toward zero on their own.
  bool tail_within_limits(const State& xs, const Input& u, BackupVerdict& out) const {
    const double v = xs[Model::kV];
    if (v == 0.0) return true;
    State at_rest = xs;
    at_rest[Model::kV] = 0.0;
    const State rate = model_.template dynamics<double>(xs, u);
    const State rest_rate = model_.template dynamics<double>(at_rest, u);
    const double travel = stop_travel(xs);
    for (int i = 0; i < num_limits_; ++i) {
      const LimitRef& l = limits_[i];
      if (l.index == Model::kV || rest_rate[l.index] != 0.0) continue;
      if (!(std::abs(xs[l.index]) + std::abs(rate[l.index] / v) * travel <= l.limit)) {
        out.violation = BackupViolation::kStateLimit;
        out.point = l.index;
        return false;
      }
    }
    return true;
  }

  /// |(dx, dy)|: the distances here are metres, far from overflow or underflow, so the square root of
  /// the sum does what std::hypot does (to an ulp) at a fraction of its cost.
  static double distance(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

  /// The covering points at state x: both bodies' headings once (one sincos each), then each point.
  void points_of(const State& x, Point2<double>* out) const {
    const auto f = model_.frames(x);
    for (int p = 0; p < num_points_; ++p) out[p] = Model::frame_point(f, points_[p].body, points_[p].offset);
  }

  /// Checks the sample at time t reached over a step of length h (the points moved by `chord` to `at`,
  /// none farther than `step`); `extra` is what the tractor axle may still travel after it (each point
  /// its travel factor times that). False (and
  /// `out` filled) on a violation.
  bool check_sample(const State& xs, const double* chord, const Point2<double>* at, double t, double h, double step,
                    double extra, double travel, double* skip_until, BackupVerdict& out) const {
    for (int i = 0; i < num_limits_; ++i) {
      const LimitRef& l = limits_[i];
      if (!(std::abs(xs[l.index]) <= l.limit * (1.0 + 1e-12))) {
        out.violation = BackupViolation::kStateLimit;
        out.point = l.index;
        out.time = t;
        return false;
      }
    }
    for (int k = 0; k < num_obstacles_; ++k) {
      // skip_until = the reach when the distances were last taken + the least of them beyond the
      // clearances: since then no distance has shrunk by more than the reach gained, so the sample
      // holds if that, plus the largest allowance this sample can need, is still short of it.
      const double reach = travel + speed_[k] * t;
      if (reach + 0.5 * (1.001 * step + speed_[k] * h) + extra * max_travel_factor_ < skip_until[k]) continue;
      const Obstacle& o = obstacles_[k];
      const double ox = o.x + o.vx * t, oy = o.y + o.vy * t;
      double least = std::numeric_limits<double>::infinity();
      for (int p = 0; p < num_points_; ++p) {
        // Between two samples the distance can dip below both ends by at most half of what the point
        // and the obstacle travel over the step (the point's chord stands for its arc at this step).
        const double allowance = 0.5 * (1.001 * chord[p] + speed_[k] * h) + extra * points_[p].travel_factor;
        double gap;
        if (o.is_disc()) {
          gap = distance(at[p].x - ox, at[p].y - oy);
        } else if (turning_[k]) {
          gap = signed_distance(o, at[p], t);
        } else {
          const double dx = at[p].x - ox, dy = at[p].y - oy;
          gap = signed_distance_local(o, {cos_[k] * dx + sin_[k] * dy, -sin_[k] * dx + cos_[k] * dy});
        }
        const double beyond = gap - keep_[p][k];
        const double margin = beyond - allowance;
        if (margin < out.min_margin) out.min_margin = margin;
        if (margin < 0.0) {
          out.violation = BackupViolation::kObstacle;
          out.point = p;
          out.obstacle = index_[k];
          out.time = t;
          return false;
        }
        least = std::min(least, beyond);
      }
      skip_until[k] = reach + least;
    }
    return true;
  }

  Model model_{};
  BackupSettings settings_{};
  double speed_error_ = 0.0;
  BackupManoeuvre preferred_ = BackupManoeuvre::kHoldSteering;
  int per_period_ = 1;
  int max_periods_ = 1;
  PointRef points_[MaxPoints];
  int num_points_ = 0;
  double max_travel_factor_ = 1.0;
  LimitRef limits_[kMaxLimits];
  int num_limits_ = 0;
  Obstacle obstacles_[MaxObstacles];
  int index_[MaxObstacles] = {};
  double speed_[MaxObstacles] = {};
  bool turning_[MaxObstacles] = {};
  double cos_[MaxObstacles] = {}, sin_[MaxObstacles] = {};  ///< of each obstacle's heading, when it does not turn
  double keep_[MaxPoints][MaxObstacles] = {};
  int num_obstacles_ = 0;
};

}  // namespace mcbf
