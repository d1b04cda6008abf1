#pragma once
// What one control step returns: its status (ControllerStatus, ordered by severity) and the Command,
// with the input to apply, the actuators' set-points, and what the step found (progress, blockage,
// detour, timings).

#include "mcbf/cbf/result.hpp"
#include "mcbf/controller/blockage.hpp"
#include "mcbf/tracking/mpc.hpp"

namespace mcbf {

enum class ControllerStatus : int {
  kOk = 0,            ///< MPC optimal, safety QP solved with every barrier row and the hard input bounds
  kMpcFallback,       ///< the MPC's QP failed: its fallback input was filtered
  kRelaxed,           ///< the safety QP needed its slack: the barrier guarantee does not hold now
  kInvalidObstacle,   ///< an obstacle was not a valid shape (Obstacle::validate): ignored, the others filtered
  kTooManyObstacles,  ///< more obstacles than the capacity: filtered against the nearest ones
  kFilterFailure,     ///< the safety QP failed: fail-safe command
  kInvalidState,      ///< the state was not finite: fail-safe command
  kStaleState,        ///< (LCM daemon) no state within the watchdog timeout: fail-safe command
  kBlocked,           ///< no progress for progress.blocked_after s while the filter holds the vehicle:
                      ///< the command is still the filter's (safe) answer; Command::blocking names why
  kBackup,            ///< the safety QP's answer was not verified by the backup check (or needed its
                      ///< slack): the command is the verified blend toward braking to a stop (safe)
  kWaiting,           ///< (LCM daemon) no state has arrived yet: the fail-safe command, not an alarm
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
    case ControllerStatus::kBlocked: return "blocked";
    case ControllerStatus::kBackup: return "backup";
    case ControllerStatus::kWaiting: return "waiting";
  }
  return "unknown";
}

constexpr int kNumControllerStatuses = 11;

/// How severe a status is: the most severe condition of a step is its status (the wire carries the
/// enum's value, which a new status appends). Backup and blocked are the least severe after ok: the
/// command is safe (verified), the vehicle only brakes, or does not get anywhere.
inline int severity(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::kOk: return 0;
    case ControllerStatus::kBackup: return 1;
    case ControllerStatus::kBlocked: return 2;
    case ControllerStatus::kMpcFallback: return 3;
    case ControllerStatus::kRelaxed: return 4;
    case ControllerStatus::kInvalidObstacle: return 5;
    case ControllerStatus::kTooManyObstacles: return 6;
    case ControllerStatus::kFilterFailure: return 7;
    case ControllerStatus::kInvalidState: return 8;
    case ControllerStatus::kWaiting: return 9;
    case ControllerStatus::kStaleState: return 10;
  }
  return 11;
}

/// The command is the fail-safe command (not the filter's answer).
inline bool is_fail_safe(ControllerStatus s) {
  return s == ControllerStatus::kFilterFailure || s == ControllerStatus::kInvalidState ||
         s == ControllerStatus::kStaleState || s == ControllerStatus::kWaiting;
}

/// What one controller step returns.
template <class Model>
struct Command {
  typename Model::Input u_safe = Model::Input::Zero();  ///< the input to apply (physical)
  typename Model::Input u_nom = Model::Input::Zero();   ///< the nominal (MPC) input it rectified
  /// The actuators' set-points u_safe leads to by the end of the period (Model::setpoint(): the MSTTR's
  /// a, δ1, δ2, the SSTTR's a, δ1), for a vehicle that takes set-points rather than the model's
  /// inputs. setpoint_valid is false only where no state is known yet to integrate from.
  typename Model::Input setpoint = Model::Input::Zero();
  bool setpoint_valid = false;
  double period = 0.0;  ///< [s] the control period: u_safe is held, and the set-points reached, over it
  ControllerStatus status = ControllerStatus::kInvalidState;
  MpcStatus mpc_status = MpcStatus::kOk;
  SafetyStatus filter_status = SafetyStatus::kOk;
  bool mpc_ran = false;   ///< the MPC ran at this step (else its input was held)
  bool filtered = false;  ///< the safety filter ran (scheme != none)
  /// Blocked and held: the filter still changed the nominal input, so the command is the filter's
  /// answer to braking to a stop instead (no creeping on at what the barriers allow).
  bool held = false;
  bool guarantee_holds = false;  ///< Theorem 2 covers this step (see SafetyResult::guarantee_holds)
  /// What the vehicle brakes by when no newer command comes in time (command_guard.hpp): the backup
  /// manoeuvre of the plan u_safe belongs to, verified with it when guarantee_holds (a fail-safe
  /// command: hold the steering).
  BackupManoeuvre stop = BackupManoeuvre::kHoldSteering;
  /// The consistency monitor (consistency.hpp) has seen a measurement the declared uncertainty
  /// ([safety.uncertainty]; none declared: an exact world) cannot explain; latched until reset().
  bool uncertainty_exceeded = false;
  /// guarantee_holds and the world is within the declared uncertainty the margins cover.
  bool guarantee_covers_uncertainty = false;
  int mpc_iterations = 0;
  int filter_iterations = 0;
  double mpc_time_us = 0.0;
  double filter_time_us = 0.0;
  double step_time_us = 0.0;  ///< the whole step, steady clock
  /// Samples the detour planner's look-ahead examined in this step (integrated by its check of the
  /// path ahead and its candidates, or of the detour being driven re-checked against the obstacles):
  /// the step's one cost that grows with the distance looked ahead.
  int lookahead_samples = 0;
  // Progress along the path (whatever reference.mode; see the top of this file).
  double reference_time = 0.0;  ///< τ the MPC's horizon started at when it last ran [s] (t in time mode)
  double progress = 0.0;        ///< arc length of the vehicle's closest point on the path [m]
  double path_distance = 0.0;   ///< from the tractor's reference point to the path [m]
  bool finished = false;        ///< the tractor is within progress.finish_distance of the path's end
  bool blocked = false;         ///< held back without progress (also the status, unless worse)
  double stalled_for = 0.0;     ///< time since the progress last grew by progress.min_progress [s]
  int num_blocking = 0;         ///< when blocked: the barriers holding the vehicle (active QP rows)
  BarrierId blocking[kMaxBlockingBarriers] = {};
  bool on_detour = false;        ///< the MPC tracks a detour around an obstructed stretch of the path
  double detour_offset = 0.0;    ///< its lateral offset [m] (positive: left of the path)
  bool path_obstructed = false;  ///< the last look ahead found the path obstructed
  bool no_detour = false;        ///< ... and no detour around it passed the check
};

}  // namespace mcbf
