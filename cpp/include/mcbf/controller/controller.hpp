#pragma once
// The controller: reference + LTV-MPC (the nominal tracker) + multi-CBF safety filter, one step()
// per control period. Built from a scenario; step() does not allocate, does not throw, and always
// returns a finite command with a status.
//
// What the MPC tracks (reference.mode): by default the reference at the vehicle's own progress along
// the path (tracking/progress.hpp): the horizon starts at the reference time τ of the vehicle's
// closest point on the path, so the speed profile is the most the vehicle drives from where it is,
// and a vehicle the filter holds back is neither chased by a reference that runs on nor raced
// forward when released. "time" tracks x_r(t), the paper's eq. (31) read literally. Either way the
// command reports the progress, the distance from the path, whether the path's end is reached, and
// `blocked` (blockage.hpp) when the filter holds the vehicle back without progress.
//
// In progress mode the controller also looks ahead (tracking/detour.hpp, every detour.check_period):
// where the path is obstructed — a barrier point of the vehicle driven along it would come within
// its safety distance of an obstacle — it plans a detour around and back, checked by forward
// simulation, and the MPC tracks that instead until the vehicle has rejoined the path. Where there is
// no detour the vehicle stays on its path; the filter stops it, and the command says blocked.
// Farther than progress.max_path_distance from the path (lost: beyond any detour), or turned more than
// progress.max_heading_error from its direction, the nominal input brakes to a stop and the command
// says blocked, rather than chase a reference that far away or drive a loop.
//
// Where the look-ahead runs (detour.deferred, controller/lookahead.hpp): by default after the command
// is out. step() then only follows a detour already found and posts what it saw; plan() does the
// check and the candidates with that, and a detour it finds is used from the next MPC step. The
// command's latency excludes the planner's work (its rollouts are the one part of the controller
// whose cost grows with the distance looked ahead). plan() may run on another thread than step()
// (the LCM daemon's planner thread) or right after it on the same one (simulate(), lock-step: every
// run deterministic); the two exchange through wait-free slots, so step() never waits for plan().
// With detour.deferred = false the look-ahead runs inside step(), before the MPC.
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
// The next step recovers by itself: nothing is latched, except the consistency monitor's finding.
//
// Declared uncertainty ([safety.uncertainty]): the filter's clearances carry the margins that cover it
// (cbf/uncertainty.hpp), and every measurement is checked against the model's prediction within it
// (consistency.hpp). Once a measurement is beyond it, Command::uncertainty_exceeded stays set and
// guarantee_covers_uncertainty is false: the command still is the filter's answer, but its guarantee
// is no longer claimed for the world the controller is in. A declared delay is also compensated: the
// step predicts, with its model and the commands it has issued, the state (and the obstacles) at the
// instant its command will take effect, and acts on that.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "mcbf/cbf/fail_safe.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/controller/blockage.hpp"
#include "mcbf/controller/command.hpp"
#include "mcbf/controller/consistency.hpp"
#include "mcbf/controller/lookahead.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/tracking/detour.hpp"
#include "mcbf/tracking/mpc.hpp"
#include "mcbf/tracking/progress.hpp"
#include "mcbf/tracking/reference.hpp"

namespace mcbf {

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

  /// Builds every component from the scenario; `scheme` overrides the scenario's. Throws ScenarioError
  /// (naming the scenario's source and the file's key) when the scenario does not fit this model or
  /// scheme; load_scenario() has already built the scenario's own model and scheme so.
  Controller(const Scenario& scenario, SafetyScheme scheme);
  explicit Controller(const Scenario& scenario) : Controller(scenario, scenario.safety.scheme) {}
  // Not copyable: the progress tracker refers to this controller's own reference.
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Forgets the warm starts, the held nominal input, the last applied input and the progress.
  void reset() {
    mpc_.reset();
    filter_.reset();
    forget_progress();
    reference_time_ = 0.0;
    has_nominal_ = false;
    has_state_ = false;
    has_time_ = false;
    next_mpc_t_ = -INFINITY;
    monitor_.reset();
    u_nom_.setZero();
    u_last_.setZero();
    if constexpr (Model::kNu == 2) u_last_ = reference_.input(0.0);  // the SSTTR's δ1 starts on the reference
  }

  /// One control step at time t [s] with the measured state and the current obstacles.
  /// With a declared delay ([safety.uncertainty] delay, measurement_delay) the step acts on the state
  /// and obstacles predicted to the instant its command takes effect (see the top of this file).
  const Command<Model>& step(double t, const State& measured, ObstacleView reported);

  /// With detour.deferred: the look-ahead of the last step that ran the MPC (its time, state, place
  /// on the path and obstacles), after its command is out; a detour found is tracked from the next
  /// MPC step. Returns the samples it examined (0: nothing new to answer, or not deferred). Bounded
  /// work, no allocation, never throws. May run on one other thread than step() (one thread at a
  /// time calls plan()); everything it shares with step() goes through the look-ahead's slots.
  int plan() { return static_cast<int>(lookahead_.run()); }
  /// detour.deferred: the look-ahead runs in plan(), not in step().
  bool deferred_planning() const { return deferred_; }

  /// The fail-safe command for a caller that has no usable state (the LCM daemon's watchdog).
  const Command<Model>& fail_safe_command(ControllerStatus why);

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
  static ControllerStatus worst(ControllerStatus a, ControllerStatus b) { return severity(a) >= severity(b) ? a : b; }

  /// The state when this step's command takes effect: the measurement describes t − measurement
  /// delay; the commands already issued act `delay` after their issue until then. Without a declared
  /// delay, the measurement itself. Bounded work (CommandHistory::predict).
  State delay_compensated(double t, const State& measured) const {
    if (!(uncertainty_.total_delay() > 0.0)) return measured;
    const State x = monitor_.history().predict(model_, measured, t - uncertainty_.measurement_delay,
                                               t + uncertainty_.delay, uncertainty_.delay);
    return x.allFinite() ? x : measured;
  }
  /// The obstacles advanced at their velocities over the same interval (as reported beyond the
  /// capacity: the filter then acts on the nearest anyway and says so).
  ObstacleView delay_compensated(ObstacleView reported) {
    const double d = uncertainty_.total_delay();
    if (!(d > 0.0) || reported.size() > MaxObstacles) return reported;
    for (int j = 0; j < reported.size(); ++j) ahead_[j] = reported[j].advanced(d);
    return ObstacleView{ahead_.data(), reported.size()};
  }

  /// [safety.uncertainty]'s bounds on the state estimate, by this model's state names.
  static State state_bounds(const UncertaintySpec& u) {
    State e;
    for (int i = 0; i < Model::kNx; ++i) e[i] = u.state.of(Model::state_name(i));
    return e;
  }

  /// What the look-ahead will search with: this step's time, state, place and obstacles (the first
  /// MaxObstacles of them; more are filtered against the nearest anyway and say so). Written into
  /// the request slot's own buffer now; published by publish_request() once the step knows the rest.
  void prepare_request(double t, const State& x, const PathLocation& place, ObstacleView obstacles) {
    auto& r = lookahead_.requests().writing();
    r.seq = ++request_seq_;
    r.t = t;
    r.x = x;
    r.place = place;
    r.num_obstacles = std::min(obstacles.size(), MaxObstacles);
    for (int j = 0; j < r.num_obstacles; ++j) r.obstacles[j] = obstacles[j];
    request_due_ = true;
  }
  /// ... and the rest: the epoch, the input applied last, blocked, the detour being driven.
  void publish_request() {
    if (!request_due_) return;
    request_due_ = false;
    auto& r = lookahead_.requests().writing();
    r.epoch = epoch_;
    r.u_last = u_last_;
    r.blocked = blockage_.state().blocked;
    r.adopted = adopted_;
    r.on_detour = on_detour_;
    r.detour_cell = detour_locator_.last().cell;
    r.detour_elapsed = r.t - detour_start_t_;
    lookahead_.requests().publish();
  }

  /// The look-ahead's latest findings: adopt the detour they name when it is new, drop the one
  /// driven when they name another or none; whether the path is obstructed.
  void take_findings() {
    if (!lookahead_.findings().take()) return;
    const LookaheadFindings& f = lookahead_.findings().taken();
    if (f.epoch != epoch_) return;  // the answer to a request from before the step forgot
    if (f.drive > adopted_) {
      auto& handoffs = lookahead_.handoffs();
      handoffs.take();
      auto& h = handoffs.taken();
      if (h.generation > adopted_) {  // f.drive's, or a later one handed over since (the newest wins)
        std::swap(detour_, h.samples);
        detour_offset_ = h.offset;
        detour_start_t_ = h.start_t;
        detour_locator_.reset();
        on_detour_ = true;
        adopted_ = h.generation;
      }
    } else if (on_detour_ && f.drive != adopted_) {
      on_detour_ = false;  // something moved into it; the look-ahead looks again from here
    }
    if (f.answered >= flags_from_) {
      path_obstructed_ = f.path_obstructed;
      no_detour_ = f.no_detour;
    }
  }

  /// On a detour: its reference for this horizon, or the end of the detour once the vehicle has
  /// rejoined the path.
  void follow_detour(const State& x) {
    if (!on_detour_) return;
    const PathLocation& d = detour_locator_.locate(x, detour_.states, detour_.distance, detour_.count, detour_.dt);
    if (d.time + N * ts_ > detour_.duration()) {  // rejoined: back on the path
      on_detour_ = false;
      path_obstructed_ = no_detour_ = false;
      flags_from_ = request_seq_;  // answers to requests from before the rejoin are stale
      return;
    }
    for (int k = 0; k <= N; ++k) {
      const double tau = d.time + k * ts_;
      const int i = std::min(static_cast<int>(tau / detour_.dt), detour_.count - 2);
      const double f = std::clamp(tau / detour_.dt - i, 0.0, 1.0);
      detour_reference_states_.col(k) = (1.0 - f) * detour_.states[i] + f * detour_.states[i + 1];
      if (k < N) detour_reference_inputs_.col(k) = detour_.inputs[i];
    }
  }

  /// |θ − θ_r| at the vehicle's place on the path, wrapped to [0, π] [rad]: θ_r interpolated on the
  /// reference's grid cell the locator found (no integration in the step).
  double heading_error(const State& x, const PathLocation& place) const {
    const auto& grid = reference_.grid_states();
    const int i = std::clamp(place.cell, 0, static_cast<int>(grid.size()) - 1);
    const int j = std::min(i + 1, static_cast<int>(grid.size()) - 1);
    const double f = std::clamp(place.time / reference_.grid_step() - i, 0.0, 1.0);
    const double theta_r = (1.0 - f) * grid[i][Model::kTheta] + f * grid[j][Model::kTheta];
    return std::abs(std::remainder(x[Model::kTheta] - theta_r, 2.0 * M_PI));
  }

  /// Forgets where the vehicle was on its path and any detour (a reset, or a clock that went back).
  void forget_progress() {
    progress_.reset();
    blockage_.reset();
    on_detour_ = false;
    path_obstructed_ = no_detour_ = false;
    request_due_ = false;
    ++epoch_;  // and so does the look-ahead, at the next request
  }

  /// The filter changed the nominal input at this step (beyond the QP's tolerance), or relaxed.
  /// A blocked vehicle that the filter lets accelerate by less than this [m/s²] is held (stopped).
  static constexpr double kHeldAcceleration = 0.1;

  bool intervened(const Command<Model>& c) const {
    if (c.filter_status == SafetyStatus::kRelaxed) return true;
    const Input u_max = model_.input_max();
    for (int i = 0; i < Model::kNu; ++i)
      if (std::abs(c.u_safe[i] - c.u_nom[i]) > 1e-6 * std::max(1.0, u_max[i])) return true;
    return false;
  }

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
      case SafetyStatus::kBackup: return ControllerStatus::kBackup;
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

  /// The declared bound on the speed estimate's error (the filter's uncertainty): it chooses the braking.
  double speed_error() const { return filter_.config().uncertainty.speed; }

  static double elapsed_us(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  }

  void fail_safe(ControllerStatus why, std::chrono::steady_clock::time_point start) {
    command_.u_safe = fail_safe_input(model_, has_state_ ? &last_state_ : nullptr, u_last_, period_, speed_error());
    filter_.forget_plan();  // what is applied is not the plan's
    command_.u_nom = u_nom_;
    command_.setpoint_valid = has_state_ || !Model::kSetpointFromState;
    command_.setpoint =
        command_.setpoint_valid ? Model::setpoint(last_state_, command_.u_safe, period_) : Model::Input::Zero();
    command_.period = period_;
    command_.status = why;
    command_.guarantee_holds = false;
    command_.stop = BackupManoeuvre::kHoldSteering;
    command_.guarantee_covers_uncertainty = false;
    command_.uncertainty_exceeded = monitor_.exceeded();
    u_last_ = command_.u_safe;
    monitor_.commanded(step_t_, command_.u_safe);
    publish_request();
    command_.step_time_us = elapsed_us(start);
  }

  Model model_;
  Reference<Model> reference_;
  Mpc mpc_;
  SafetyScheme scheme_;
  Filter filter_;
  FilterResult result_{};
  Command<Model> command_{};
  PathProgress<Model> progress_;
  BlockageMonitor blockage_;
  InitialSpec initial_;
  ReferenceMode reference_mode_;
  double finish_distance_;
  double max_path_distance_;
  double max_heading_error_;
  double end_x_ = 0.0, end_y_ = 0.0;  // the path's end (tractor point)
  double reference_time_ = 0.0;
  Lookahead<Model, MaxObstacles> lookahead_;
  // Before the monitor, which is built from it. The controller's own copy: delay compensation
  // applies whatever the scheme (with scheme = none the filter's configuration carries none).
  DeclaredUncertainty uncertainty_;
  ConsistencyMonitor<Model, MaxObstacles> monitor_;
  std::array<Obstacle, MaxObstacles> ahead_{};  // the obstacles when the command takes effect
  bool deferred_ = true;                        // detour.deferred
  bool request_due_ = false;                    // prepared at this step's MPC, published at its end
  std::uint64_t request_seq_ = 0;
  std::uint32_t epoch_ = 0;       // counts the times the step forgot its progress (see lookahead.hpp)
  std::uint32_t adopted_ = 0;     // the generation of the last detour adopted
  std::uint64_t flags_from_ = 0;  // findings answering an earlier request leave the flags alone
  double step_t_ = 0.0;           // the time of the step under way (the fail-safe's command is noted at it)
  RolloutSamples<Model> detour_;
  TrackLocator<Model> detour_locator_{15.0, 5.0};
  typename Mpc::ReferenceStates detour_reference_states_ = Mpc::ReferenceStates::Zero();
  typename Mpc::ReferenceInputs detour_reference_inputs_ = Mpc::ReferenceInputs::Zero();
  bool detours_ = false;
  bool on_detour_ = false;
  bool path_obstructed_ = false, no_detour_ = false;
  double detour_offset_ = 0.0;
  double detour_start_t_ = 0.0;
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

template <class Model, int MaxObstacles, int N>
Controller<Model, MaxObstacles, N>::Controller(const Scenario& scenario, SafetyScheme scheme) try
    : model_(ScenarioModel<Model>::make(scenario)),
      reference_(model_, reference_config(scenario), scenario.source + ": reference"),
      mpc_(model_, mpc_settings<Model>(scenario)),
      scheme_(scheme),
      filter_(model_, filter_config(scenario, model_, scheme)),
      progress_(reference_),
      blockage_(scenario.progress),
      initial_(scenario.initial),
      reference_mode_(scenario.reference.mode),
      finish_distance_(scenario.progress.finish_distance),
      max_path_distance_(scenario.progress.max_path_distance),
      max_heading_error_(scenario.progress.max_heading_error),
      lookahead_(model_, reference_, filter_.config(), scenario.reference.speed, detour_settings(scenario)),
      uncertainty_(declared_uncertainty(scenario.safety.uncertainty)),
      monitor_(model_, state_bounds(scenario.safety.uncertainty), uncertainty_, scenario.safety.uncertainty.monitor),
      detour_(0),
      ts_(scenario.mpc.ts),
      period_(scenario.safety.period > 0.0 ? scenario.safety.period : scenario.mpc.ts) {
  if (scenario.mpc.horizon != N)
    throw std::invalid_argument(scenario.source + ": mpc.horizon = " + std::to_string(scenario.mpc.horizon) +
                                ": this controller is compiled for N = " + std::to_string(N));
  // The path's end: the reference's tractor point where it has covered the path's length.
  const auto& distance = reference_.grid_distance();
  const std::size_t end =
      std::lower_bound(distance.begin(), distance.end(), reference_.path().length() - 1e-9) - distance.begin();
  const State& x_end = reference_.grid_states()[std::min(end, distance.size() - 1)];
  end_x_ = x_end[Model::kX1];
  end_y_ = x_end[Model::kY1];
  detours_ = reference_mode_ == ReferenceMode::kProgress && lookahead_.enabled();
  deferred_ = scenario.detour.deferred;
  detour_.resize(lookahead_.capacity());
  blockage_.set_position_error(uncertainty_.position);
  reset();
} catch (const std::invalid_argument& e) {
  // A ScenarioError in the file's words: the components name their own settings
  // ("safety_filter.points[0]..."), which the file calls safety.points[0]; the user needs the file too.
  std::string what = e.what();
  const std::string filter_key = "safety_filter";
  if (what.rfind(filter_key, 0) == 0) what.replace(0, filter_key.size(), "safety");
  if (what.rfind(scenario.source, 0) == 0) throw ScenarioError(what);
  throw ScenarioError(scenario.source + ": " + what);
}

template <class Model, int MaxObstacles, int N>
auto Controller<Model, MaxObstacles, N>::step(double t, const State& measured, ObstacleView reported)
    -> const Command<Model>& {
  const auto start = std::chrono::steady_clock::now();
  Command<Model>& c = command_;
  c.mpc_ran = false;
  c.filtered = c.held = false;
  c.guarantee_holds = false;
  c.guarantee_covers_uncertainty = false;
  c.mpc_iterations = c.filter_iterations = c.lookahead_samples = 0;
  c.mpc_time_us = c.filter_time_us = 0.0;
  c.mpc_status = MpcStatus::kOk;
  c.filter_status = SafetyStatus::kOk;
  if (!measured.allFinite() || !std::isfinite(t)) {
    fail_safe(ControllerStatus::kInvalidState, start);
    return c;
  }
  step_t_ = t;
  c.uncertainty_exceeded = monitor_.check(t, measured, reported);
  const State x = delay_compensated(t, measured);
  const ObstacleView obstacles = delay_compensated(reported);
  last_state_ = x;
  has_state_ = true;
  ControllerStatus status = ControllerStatus::kOk;

  const bool clock_went_back = has_time_ && t < last_t_;
  last_t_ = t;
  has_time_ = true;
  if (clock_went_back) forget_progress();
  // The windowed search follows the vehicle; far from where it last was (a jump of the state),
  // it can miss the path, so a distance that would mean "lost" is checked by a full search.
  if (progress_.locate(x).distance > max_path_distance_) {
    progress_.reset();
    progress_.locate(x);
  }
  const PathLocation& place = progress_.last();
  c.progress = place.arc_length;
  c.path_distance = place.distance;
  c.finished = std::hypot(x[Model::kX1] - end_x_, x[Model::kY1] - end_y_) <= finish_distance_;
  c.blocked = false;
  c.num_blocking = 0;
  // Farther from the path than any detour goes: whatever the MPC would do, linearised about a
  // reference that far away, is no longer tracking. Brake to a stop (the filter still acts) and
  // say blocked, rather than run away.
  // So is a tractor turned more than max_heading_error away from the path's direction: going on
  // would be a loop, not progress.
  const bool lost = reference_mode_ == ReferenceMode::kProgress &&
                    (place.distance > max_path_distance_ || heading_error(x, place) > max_heading_error_);
  if (lost) {
    u_nom_ = fail_safe_input(model_, &x, u_last_, period_, speed_error());
    has_nominal_ = true;
    if (on_detour_ || path_obstructed_) {  // beyond any detour: forget it, and the search
      on_detour_ = path_obstructed_ = no_detour_ = false;
      ++epoch_;
    }
    next_mpc_t_ = -INFINITY;
  } else if (!has_nominal_ || clock_went_back || t >= next_mpc_t_ - 1e-9 * ts_) {
    if (clock_went_back) next_mpc_t_ = -INFINITY;
    const Input* u_prev = (Model::kNu == 2) ? &u_last_ : nullptr;  // the SSTTR's steering-rate rows
    if (detours_) {
      take_findings();  // deferred: what the look-ahead found since the last request
      prepare_request(t, x, place, obstacles);
      if (!deferred_) {  // the look-ahead inside the step, with what it saw before this step
        publish_request();
        c.lookahead_samples = static_cast<int>(lookahead_.run());
        take_findings();
      }
      follow_detour(x);
    }
    reference_time_ = reference_mode_ == ReferenceMode::kProgress ? place.time : t;
    const auto& r = on_detour_ ? mpc_.step(x, detour_reference_states_, detour_reference_inputs_, u_prev)
                               : mpc_.step(reference_time_, x, reference_, u_prev);
    c.mpc_ran = true;
    c.mpc_status = r.status;
    c.mpc_iterations = r.qp_iterations;
    c.mpc_time_us = r.duration_us;
    u_nom_ =
        without_reversal(model_, x, r.u, period_, speed_error());  // the MPC's model may back up; no reference does
    has_nominal_ = true;
    next_mpc_t_ = (std::isfinite(next_mpc_t_) && t - next_mpc_t_ < ts_) ? next_mpc_t_ + ts_ : t + ts_;
    if (r.status != MpcStatus::kOk && r.status != MpcStatus::kStateBoundsRelaxed)
      status = ControllerStatus::kMpcFallback;
  }
  c.u_nom = u_nom_;
  c.reference_time = reference_time_;
  c.on_detour = on_detour_;
  c.detour_offset = on_detour_ ? detour_offset_ : 0.0;
  c.path_obstructed = path_obstructed_;
  c.no_detour = no_detour_;

  if (scheme_ == SafetyScheme::kNone) {
    c.u_safe = u_nom_;
    c.guarantee_holds = false;
    c.stop = BackupManoeuvre::kHoldSteering;
  } else {
    const ControllerStatus before_filter = status;
    SafetyStatus fs = filter_.filter(x, obstacles, u_nom_, result_, &u_last_);
    c.filtered = true;
    c.filter_iterations = result_.qp_iterations;
    double filter_time = result_.total_time;
    bool usable = fs != SafetyStatus::kQpFailure && fs != SafetyStatus::kInvalidState && result_.u_safe.allFinite();
    c.u_safe = result_.u_safe;
    // Held: blocked, the filter still changes the nominal input, and what it lets through does not
    // even speed the vehicle up (kHeldAcceleration). Going on at what the barriers allow is no progress
    // (through a gate its discs barely fit, a few millimetres a step for minutes): brake to a stop
    // instead, through the filter, and stay blocked until the filter lets the nominal input accelerate
    // the vehicle again (the obstacle moving off, a detour found), when it goes on by itself.
    if (usable && !lost && blockage_.state().blocked && intervened(c) &&
        Model::setpoint(x, c.u_safe, period_)[0] < kHeldAcceleration) {
      fs = filter_.refilter(x, obstacles, fail_safe_input(model_, &x, u_last_, period_, speed_error()), result_,
                            &u_last_);
      c.filter_iterations += result_.qp_iterations;
      filter_time += result_.total_time;
      usable = fs != SafetyStatus::kQpFailure && fs != SafetyStatus::kInvalidState && result_.u_safe.allFinite();
      c.u_safe = result_.u_safe;
      c.held = true;
    }
    c.filter_status = fs;
    c.filter_time_us = filter_time * 1e6;
    c.guarantee_holds = result_.guarantee_holds();
    c.stop = result_.backup != BackupOutcome::kOff ? result_.backup_manoeuvre : BackupManoeuvre::kHoldSteering;
    if (!usable) {
      fail_safe(ControllerStatus::kFilterFailure, start);
      return c;
    }
    status = worst(before_filter, from_filter(fs));
  }
  if (!within_input_bounds(c.u_safe)) {
    fail_safe(ControllerStatus::kFilterFailure, start);
    return c;
  }
  u_last_ = c.u_safe;
  c.setpoint = Model::setpoint(x, c.u_safe, period_);
  c.setpoint_valid = true;
  c.period = period_;
  monitor_.commanded(t, c.u_safe);
  c.guarantee_covers_uncertainty = c.guarantee_holds && !c.uncertainty_exceeded;
  const bool at_end = place.arc_length >= reference_.path().length() - finish_distance_;
  const BlockageState& b = blockage_.update(t, place.arc_length, c.finished, at_end, c.filtered && intervened(c),
                                            c.filtered ? &result_ : nullptr);
  c.stalled_for = b.stalled_for;
  c.num_blocking = b.num_blocking;
  for (int i = 0; i < b.num_blocking; ++i) c.blocking[i] = b.blocking[i];
  c.blocked = b.blocked || lost;
  if (c.blocked) status = worst(status, ControllerStatus::kBlocked);
  c.status = status;
  publish_request();  // deferred: for plan(), with what the step knows now
  c.step_time_us = elapsed_us(start);
  return c;
}

template <class Model, int MaxObstacles, int N>
auto Controller<Model, MaxObstacles, N>::fail_safe_command(ControllerStatus why) -> const Command<Model>& {
  command_.lookahead_samples = 0;
  fail_safe(why, std::chrono::steady_clock::now());
  return command_;
}

// Compiled once, in the library (cpp/src/instantiations_*.cpp), for both models at the default sizes:
// a translation unit that uses them compiles none of their work again.
extern template class Controller<Msttr>;
extern template class Controller<Ssttr>;

}  // namespace mcbf
