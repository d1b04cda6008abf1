#pragma once
// The consistency monitor: is what the controller measures explainable by its model within the
// uncertainty it was told of? Each new measurement is compared with the model's prediction from the
// previous one under the input the controller commanded in between. The difference is allowed what the
// declared bounds can produce — both measurements' errors (the earlier one carried through the
// linearised flow), the wheelbase intervals' effect on the dynamics, and a delay's worth of the change
// of input — plus the integration's own tolerance. More than that, and the world is not the one the
// margins cover: the monitor latches `exceeded`, and every later command says its guarantee does not
// cover the uncertainty (undeclared noise, delay or model error is reported, never silent). Obstacles
// are checked the same way against their reported constant velocity.
//
// Zero declared uncertainty allows only the tolerance: an exact world (the simulator without [sensing],
// [actuation], [plant]) never trips it, any undeclared deviation the controller can see does.
// Allocation-free; a handful of model evaluations per step.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/controller/command_history.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/obstacle.hpp"

namespace mcbf {

/// What the monitor found wrong first (kNone while consistent).
enum class Inconsistency : int { kNone = 0, kState = 1, kObstacle = 2 };

template <class Model, int MaxObstacles>
class ConsistencyMonitor {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;

  /// `state_bounds`: |estimate − truth| per state; `u`: the rest of the declared uncertainty.
  ConsistencyMonitor(const Model& model, const State& state_bounds, const DeclaredUncertainty& u, bool enabled)
      : model_(model), e_(state_bounds), u_(u), enabled_(enabled), corners_{model, model, model, model} {
    double l1[2], l2[2];
    const auto& p = model.params();
    uncertainty_detail::interval(p.l1, u.l1_low, u.l1_high, l1[0], l1[1]);
    uncertainty_detail::interval(p.l2, u.l2_low, u.l2_high, l2[0], l2[1]);
    for (int i = 0; i < 4; ++i) {
      auto q = p;
      q.l1 = l1[i & 1];
      q.l2 = l2[i >> 1];
      corners_[i] = Model(q);
    }
    wheelbases_declared_ = l1[0] != l1[1] || l2[0] != l2[1];
    reset();
  }

  void reset() {
    has_previous_ = false;
    history_.reset();
    exceeded_ = false;
    what_ = Inconsistency::kNone;
    index_ = -1;
    excess_ = 0.0;
    first_t_ = 0.0;
  }

  /// The command issued at time t (the monitor predicts under the commands it was told of).
  void commanded(double t, const Input& u) { history_.push(t, u); }

  /// The commands issued lately (the controller's delay compensation predicts with them too).
  const CommandHistory<Model>& history() const { return history_; }

  /// A new measurement. Returns exceeded(): once the uncertainty is exceeded, it stays so until reset().
  bool check(double t, const State& x, ObstacleView obstacles) {
    if (!enabled_) return false;
    if (has_previous_ && !exceeded_ && history_.size() > 0) {
      const double dt = t - t_prev_;
      if (dt > 0.0 && dt <= kMaxInterval) compare(t, dt, x, obstacles);
    }
    t_prev_ = t;
    x_prev_ = x;
    num_prev_ = std::min(obstacles.size(), MaxObstacles);
    for (int j = 0; j < num_prev_; ++j) obstacles_prev_[j] = obstacles[j];
    has_previous_ = x.allFinite();
    return exceeded_;
  }

  bool exceeded() const { return exceeded_; }
  Inconsistency what() const { return what_; }
  int index() const { return index_; }       ///< the state or obstacle index that exceeded first
  double excess() const { return excess_; }  ///< by how much its residual passed its allowance
  double first_time() const { return first_t_; }

 private:
  static constexpr double kMaxInterval = 1.0;    // longer gaps (a restart) are not predicted across
  static constexpr double kAbsTolerance = 1e-4;  // integration (RK4 in kStep steps against the plant) and rounding
  static constexpr double kRelTolerance = 1e-9;
  static constexpr double kSlack = 1.25;  // the allowance is first order: room for the rest

  void compare(double t, double dt, const State& x, ObstacleView obstacles) {
    const Input& u = history_.latest();  // the last command: the one in force since the last measurement
    const int n = std::max(1, static_cast<int>(std::ceil(dt / kStep - 1e-9)));
    State predicted = x_prev_;
    for (int i = 0; i < n; ++i) predicted = rk4_step(model_, predicted, u, dt / n);
    if (!predicted.allFinite()) return;

    // |A| and |B| bounded along the interval by their values at its two ends (they change with it:
    // v cos θ as θ turns, say).
    StateMatrix a, a1;
    InputMatrix b, b1;
    model_.jacobians(x_prev_, u, a, b);
    model_.jacobians(predicted, u, a1, b1);
    a = a.cwiseAbs().cwiseMax(a1.cwiseAbs());
    b = b.cwiseAbs().cwiseMax(b1.cwiseAbs());
    // |∂Φ/∂x0| <= exp(dt |A|) elementwise: its series to 4th order (the chains of these models,
    // e.g. ω → δ → θ → y, are at most that deep).
    const StateMatrix m = dt * a;
    // (lazyProduct: 8×8 products are cheaper coefficient by coefficient than through Eigen's GEMM.)
    const StateMatrix m2 = m.lazyProduct(m);
    const StateMatrix m3 = m2.lazyProduct(m);
    const StateMatrix m4 = m2.lazyProduct(m2);
    const StateMatrix carry = StateMatrix::Identity() + m + 0.5 * m2 + m3 / 6.0 + m4 / 24.0;
    // A delayed actuator applies, for up to the declared delay, a command issued up to that long before
    // the last one instead: the largest such change of input.
    const double delay = u_.total_delay();
    const Input change =
        delay > 0.0 ? history_.largest_change_since(history_.latest_time() - delay - dt) : Input::Zero();
    const State from_input = std::min(delay, dt) * (b * change);
    // ... and the motion that produces, through the nonlinear flow: the prediction under the schedule
    // of exactly the declared delays (the measurements describe t − measurement_delay; a command acts
    // `delay` after its issue) against the one under the last command alone.
    State from_schedule = State::Zero();
    if (delay > 0.0) {
      const State scheduled =
          history_.predict(model_, x_prev_, t_prev_ - u_.measurement_delay, t - u_.measurement_delay, u_.delay);
      if (scheduled.allFinite()) from_schedule = (scheduled - predicted).cwiseAbs();
    }
    // The wheelbase intervals: the largest change of the dynamics at either end of the interval.
    // (At both ends of the interval: the change can grow along it, e.g. with the steering.)
    const State f0 = wheelbases_declared_ ? model_.template dynamics<double>(x_prev_, u) : State::Zero();
    const State f1 = wheelbases_declared_ ? model_.template dynamics<double>(predicted, u) : State::Zero();
    State from_model = State::Zero();
    if (wheelbases_declared_)
      for (const Model& corner : corners_) {
        from_model = from_model.cwiseMax(dt * (corner.template dynamics<double>(x_prev_, u) - f0).cwiseAbs());
        from_model = from_model.cwiseMax(dt * (corner.template dynamics<double>(predicted, u) - f1).cwiseAbs());
      }
    const State allowed = kSlack * (e_ + carry * (e_ + from_input + from_model) + from_schedule) +
                          State::Constant(kAbsTolerance) + kRelTolerance * x.cwiseAbs();
    for (int i = 0; i < Model::kNx; ++i) {
      double r = std::abs(x[i] - predicted[i]);
      if (i == Model::kTheta) r = std::abs(std::remainder(x[i] - predicted[i], 2.0 * M_PI));
      if (r > allowed[i]) return latch(t, Inconsistency::kState, i, r - allowed[i]);
    }
    if (obstacles.size() != num_prev_) return;  // a changed list: nothing to match
    for (int j = 0; j < num_prev_; ++j) {
      const Obstacle& o = obstacles[j];
      const Obstacle expected = obstacles_prev_[j].advanced(dt);
      // Each report within its own declared error of the truth (the obstacle's, else the default).
      const double allowed_position =
          kSlack * (obstacle_position_error(o, u_) + obstacle_position_error(expected, u_)) + kAbsTolerance;
      const double allowed_radius =
          kSlack * (obstacle_radius_error(o, u_) + obstacle_radius_error(expected, u_)) + kAbsTolerance;
      if (o.kind != expected.kind || o.num_vertices != expected.num_vertices) continue;  // another shape now
      // How far it moved from where it was expected: its centre, or for a shape the farthest vertex
      // (a turn shows there).
      double dp = std::hypot(o.x - expected.x, o.y - expected.y);
      if (!o.is_disc())
        for (int i = 0; i < o.num_vertices; ++i) {
          const Point2<double> a = o.vertex(i), b = expected.vertex(i);
          dp = std::max(dp, std::hypot(a.x - b.x, a.y - b.y));
        }
      const double dr = std::abs(o.radius - expected.radius);
      const double scale = kRelTolerance * (std::abs(o.x) + std::abs(o.y));
      if (dp > allowed_position + scale) return latch(t, Inconsistency::kObstacle, j, dp - allowed_position);
      if (dr > allowed_radius) return latch(t, Inconsistency::kObstacle, j, dr - allowed_radius);
    }
  }

  void latch(double t, Inconsistency what, int index, double excess) {
    exceeded_ = true;
    what_ = what;
    index_ = index;
    excess_ = excess;
    first_t_ = t;
  }

  static constexpr double kStep = 0.1;  // RK4 over a 0.2 s period in two steps errs by ~1e-7: under the tolerance

  Model model_;
  State e_;
  DeclaredUncertainty u_;
  bool enabled_;
  std::array<Model, 4> corners_;      // the model at the corners of the (l1, l2) intervals
  bool wheelbases_declared_ = false;  // else the corners are the model: nothing to compare
  bool has_previous_ = false;
  double t_prev_ = 0.0;
  State x_prev_ = State::Zero();
  Obstacle obstacles_prev_[MaxObstacles] = {};
  int num_prev_ = 0;
  CommandHistory<Model> history_;
  bool exceeded_ = false;
  Inconsistency what_ = Inconsistency::kNone;
  int index_ = -1;
  double excess_ = 0.0;
  double first_t_ = 0.0;
};

}  // namespace mcbf
