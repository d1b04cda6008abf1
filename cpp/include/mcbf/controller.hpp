#pragma once
// The controller: reference + LTV-MPC (the nominal tracker) + multi-CBF safety filter, one step()
// per control period. Built from a scenario; step() does not allocate, does not throw, and always
// returns a finite command with a status.
//
// Rates: step() is called at the safety filter's period (scenario safety.period, default the MPC's
// T_s). The MPC runs when a T_s has passed since it last ran; in between its input is held and only
// the filter runs — a faster filter rectifies the same nominal input against a fresher state.
//
// Failures (ControllerStatus, most severe wins):
//   the MPC fails            → its documented fallback input (previous plan, or the reference input)
//                               is the nominal; the filter still rectifies it (kMpcFallback)
//   the safety QP is infeasible → the relaxed QP's input (kRelaxed: no guarantee at this step)
//   too many obstacles       → filtered against the `capacity` nearest ones (kTooManyObstacles)
//   an invalid obstacle      → ignored, the others filtered (kInvalidObstacle)
//   a non-finite state, or the safety QP fails → the fail-safe command (fail_safe.hpp):
//                               brake to a stop, steering held (kInvalidState, kFilterFailure)
//   last line of defence: a command that is not finite or not within the input bounds, whatever
//                               produced it, is replaced by the fail-safe command (kFilterFailure)
//   time going backwards (a restarted clock) → the MPC runs again at once instead of holding its
//                               input until the old schedule comes round
// The next step recovers by itself: nothing is latched.

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "mcbf/cbf/fail_safe.hpp"
#include "mcbf/tracking/mpc.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/tracking/reference.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/scenario/config.hpp"

namespace mcbf {

enum class ControllerStatus : int {
  kOk = 0,            ///< MPC optimal, safety QP solved with every barrier row and the hard input bounds
  kMpcFallback,       ///< the MPC's QP failed: its fallback input was filtered
  kRelaxed,           ///< the safety QP needed its slack: the barrier guarantee does not hold now
  kInvalidObstacle,   ///< an obstacle was not finite or had radius <= 0: ignored, the others filtered
  kTooManyObstacles,  ///< more obstacles than the capacity: filtered against the nearest ones
  kFilterFailure,     ///< the safety QP failed: fail-safe command
  kInvalidState,      ///< the state was not finite: fail-safe command
  kStaleState,        ///< (LCM daemon) no state within the watchdog timeout: fail-safe command
};

inline const char* to_string(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::kOk: return "ok";
    case ControllerStatus::kMpcFallback: return "mpc_fallback";
    case ControllerStatus::kRelaxed: return "relaxed";
    case ControllerStatus::kInvalidObstacle: return "invalid_obstacle";
    case ControllerStatus::kTooManyObstacles: return "too_many_obstacles";
    case ControllerStatus::kFilterFailure: return "filter_failure";
    case ControllerStatus::kInvalidState: return "invalid_state";
    case ControllerStatus::kStaleState: return "stale_state";
  }
  return "unknown";
}

constexpr int kNumControllerStatuses = 8;

/// The command is the fail-safe command (not the filter's answer).
inline bool is_fail_safe(ControllerStatus s) {
  return s == ControllerStatus::kFilterFailure || s == ControllerStatus::kInvalidState ||
         s == ControllerStatus::kStaleState;
}

/// What one controller step returns.
template <class Model>
struct Command {
  typename Model::Input u_safe = Model::Input::Zero();  ///< the input to apply (physical)
  typename Model::Input u_nom = Model::Input::Zero();   ///< the nominal (MPC) input it rectified
  ControllerStatus status = ControllerStatus::kInvalidState;
  MpcStatus mpc_status = MpcStatus::kOk;
  SafetyStatus filter_status = SafetyStatus::kOk;
  bool mpc_ran = false;          ///< the MPC ran at this step (else its input was held)
  bool filtered = false;         ///< the safety filter ran (scheme != none)
  bool guarantee_holds = false;  ///< Theorem 2 covers this step (see SafetyResult::guarantee_holds)
  int mpc_iterations = 0;
  int filter_iterations = 0;
  double mpc_time_us = 0.0;
  double filter_time_us = 0.0;
  double step_time_us = 0.0;     ///< the whole step, steady clock
};

/// The controller for `Model` with room for `MaxObstacles` obstacles and horizon `N`.
template <class Model, int MaxObstacles = kObstacleCapacity, int N = 5>
class Controller {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Filter = SafetyFilter<Model, MaxObstacles>;
  using FilterResult = typename Filter::Result;
  using Mpc = LtvMpc<Model, N>;
  static constexpr int kCapacity = MaxObstacles;
  static constexpr int kHorizon = N;

  /// Builds every component from the scenario; `scheme` overrides the scenario's. Throws
  /// std::invalid_argument (naming the scenario's source and the key) when the scenario does not fit
  /// this model.
  Controller(const Scenario& scenario, SafetyScheme scheme) try
      : model_(ScenarioModel<Model>::make(scenario)),
        reference_(model_, reference_config(scenario), scenario.source + ": reference"),
        mpc_(model_, mpc_settings<Model>(scenario)),
        scheme_(scheme),
        filter_(model_, filter_config(scenario, model_, scheme)),
        initial_(scenario.initial),
        ts_(scenario.mpc.ts),
        period_(scenario.safety.period > 0.0 ? scenario.safety.period : scenario.mpc.ts) {
    if (scenario.mpc.horizon != N)
      throw std::invalid_argument(scenario.source + ": mpc.horizon = " + std::to_string(scenario.mpc.horizon) +
                                  ": this controller is compiled for N = " + std::to_string(N));
    reset();
  } catch (const std::invalid_argument& e) {
    // The components name the key ("safety_filter.points[0]..."); the user needs the file too.
    const std::string what = e.what();
    if (what.rfind(scenario.source, 0) == 0) throw;
    throw std::invalid_argument(scenario.source + ": " + what);
  }
  explicit Controller(const Scenario& scenario) : Controller(scenario, scenario.safety.scheme) {}

  /// Forgets the warm starts, the held nominal input and the last applied input.
  void reset() {
    mpc_.reset();
    filter_.reset();
    has_nominal_ = false;
    has_state_ = false;
    has_time_ = false;
    next_mpc_t_ = -INFINITY;
    u_nom_.setZero();
    u_last_.setZero();
    if constexpr (Model::kNu == 2) u_last_ = reference_.input(0.0);  // the SSTTR's δ1 starts on the reference
  }

  /// One control step at time t [s] with the measured state and the current obstacles.
  const Command<Model>& step(double t, const State& x, ObstacleView obstacles) {
    const auto start = std::chrono::steady_clock::now();
    Command<Model>& c = command_;
    c.mpc_ran = false;
    c.filtered = false;
    c.guarantee_holds = false;
    c.mpc_iterations = c.filter_iterations = 0;
    c.mpc_time_us = c.filter_time_us = 0.0;
    c.mpc_status = MpcStatus::kOk;
    c.filter_status = SafetyStatus::kOk;
    if (!x.allFinite() || !std::isfinite(t)) {
      fail_safe(ControllerStatus::kInvalidState, start);
      return c;
    }
    last_state_ = x;
    has_state_ = true;
    ControllerStatus status = ControllerStatus::kOk;

    const bool clock_went_back = has_time_ && t < last_t_;
    last_t_ = t;
    has_time_ = true;
    if (!has_nominal_ || clock_went_back || t >= next_mpc_t_ - 1e-9 * ts_) {
      if (clock_went_back) next_mpc_t_ = -INFINITY;
      const Input* u_prev = (Model::kNu == 2) ? &u_last_ : nullptr;  // the SSTTR's steering-rate rows
      const auto& r = mpc_.step(t, x, reference_, u_prev);
      c.mpc_ran = true;
      c.mpc_status = r.status;
      c.mpc_iterations = r.qp_iterations;
      c.mpc_time_us = r.duration_us;
      u_nom_ = r.u;
      has_nominal_ = true;
      next_mpc_t_ = (std::isfinite(next_mpc_t_) && t - next_mpc_t_ < ts_) ? next_mpc_t_ + ts_ : t + ts_;
      if (r.status != MpcStatus::kOk && r.status != MpcStatus::kStateBoundsRelaxed) status = ControllerStatus::kMpcFallback;
    }
    c.u_nom = u_nom_;

    if (scheme_ == SafetyScheme::kNone) {
      c.u_safe = u_nom_;
      c.guarantee_holds = false;
    } else {
      const SafetyStatus fs = filter_.filter(x, obstacles, u_nom_, result_);
      c.filtered = true;
      c.filter_status = fs;
      c.filter_iterations = result_.qp_iterations;
      c.filter_time_us = result_.total_time * 1e6;
      c.guarantee_holds = result_.guarantee_holds();
      if (fs == SafetyStatus::kQpFailure || fs == SafetyStatus::kInvalidState || !result_.u_safe.allFinite()) {
        fail_safe(ControllerStatus::kFilterFailure, start);
        return c;
      }
      c.u_safe = result_.u_safe;
      status = worst(status, from_filter(fs));
    }
    if (!within_input_bounds(c.u_safe)) {
      fail_safe(ControllerStatus::kFilterFailure, start);
      return c;
    }
    u_last_ = c.u_safe;
    c.status = status;
    c.step_time_us = elapsed_us(start);
    return c;
  }

  /// The fail-safe command for a caller that has no usable state (the LCM daemon's watchdog).
  const Command<Model>& fail_safe_command(ControllerStatus why) {
    fail_safe(why, std::chrono::steady_clock::now());
    return command_;
  }

  /// The scenario's initial state: the reference at t = 0 moved by the scenario's [initial] offsets.
  State initial_state() const { return mcbf::initial_state(initial_, reference_); }
  const Model& model() const { return model_; }
  const Reference<Model>& reference() const { return reference_; }
  const Mpc& mpc() const { return mpc_; }
  const Filter& filter() const { return filter_; }
  Filter& filter() { return filter_; }
  /// Diagnostics of the last filter step (every barrier's values, rows, margins; the QP).
  const FilterResult& filter_result() const { return result_; }
  const Command<Model>& last_command() const { return command_; }
  SafetyScheme scheme() const { return scheme_; }
  double mpc_period() const { return ts_; }
  /// The period step() should be called at [s].
  double period() const { return period_; }

 private:
  static ControllerStatus worst(ControllerStatus a, ControllerStatus b) { return static_cast<int>(a) >= static_cast<int>(b) ? a : b; }

  static ControllerStatus from_filter(SafetyStatus s) {
    switch (s) {
      case SafetyStatus::kOk: return ControllerStatus::kOk;
      case SafetyStatus::kRelaxed: return ControllerStatus::kRelaxed;
      case SafetyStatus::kInvalidNominal: return ControllerStatus::kMpcFallback;
      case SafetyStatus::kInvalidObstacle: return ControllerStatus::kInvalidObstacle;
      case SafetyStatus::kTooManyObstacles: return ControllerStatus::kTooManyObstacles;
      case SafetyStatus::kRelativeDegreeMismatch: return ControllerStatus::kOk;  // the row is still used; flagged
      case SafetyStatus::kQpFailure: return ControllerStatus::kFilterFailure;
      case SafetyStatus::kInvalidState: return ControllerStatus::kInvalidState;
    }
    return ControllerStatus::kFilterFailure;
  }

  /// Finite and within the physical input bounds (to a relative 1e-9: the QP's own tolerance).
  bool within_input_bounds(const Input& u) const {
    const Input u_max = model_.input_max();
    for (int i = 0; i < Model::kNu; ++i)
      if (!std::isfinite(u[i]) || std::abs(u[i]) > u_max[i] * (1.0 + 1e-9)) return false;
    return true;
  }

  static double elapsed_us(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  }

  void fail_safe(ControllerStatus why, std::chrono::steady_clock::time_point start) {
    command_.u_safe = fail_safe_input(model_, has_state_ ? &last_state_ : nullptr, u_last_);
    command_.u_nom = u_nom_;
    command_.status = why;
    command_.guarantee_holds = false;
    u_last_ = command_.u_safe;
    command_.step_time_us = elapsed_us(start);
  }

  Model model_;
  Reference<Model> reference_;
  Mpc mpc_;
  SafetyScheme scheme_;
  Filter filter_;
  FilterResult result_{};
  Command<Model> command_{};
  InitialSpec initial_;
  double ts_;
  double period_;
  bool has_nominal_ = false;
  bool has_state_ = false;
  bool has_time_ = false;
  double last_t_ = 0.0;
  double next_mpc_t_ = -INFINITY;
  Input u_nom_ = Input::Zero();
  Input u_last_ = Input::Zero();
  State last_state_ = State::Zero();
};

}  // namespace mcbf
