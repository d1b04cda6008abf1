#pragma once
// What one safety-filter step returns: a status, the safe input, and diagnostics for every
// barrier (values, level-set functions, rows, margins, activity) and for the QP. Fixed-size: the
// caller owns one result and the filter overwrites it each step without allocating.

#include <Eigen/Core>
#include <limits>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/qp/problem.hpp"

namespace mcbf {

/// Outcome of a filter step, ordered by severity: when several conditions hold the most severe is
/// reported (the result's flags still record each of them).
enum class SafetyStatus : int {
  kOk = 0,                  ///< the QP with every barrier row and the hard input bounds was solved: the
                            ///< HOCBF conditions hold at this step.
  kRelaxed,                 ///< that QP was infeasible; the relaxed QP (one slack on the barrier rows, input
                            ///< bounds still hard) was solved. The guarantee does NOT hold at this step.
  kInvalidNominal,          ///< the nominal input was not finite: filtered with w_nom = 0 instead.
  kInvalidObstacle,         ///< an obstacle was not finite or had radius <= 0: it was ignored, the others filtered.
  kTooManyObstacles,        ///< more valid obstacles than the capacity: the filter acted on the `capacity`
                            ///< obstacles with the least clearance and ignored the rest (counted).
  kRelativeDegreeMismatch,  ///< an input appeared below a barrier's relative degree at this state: its
                            ///< row is not a valid HOCBF condition here (the row is still used).
  kQpFailure,               ///< the solver failed (iteration limit, numerical): u_safe = nominal clipped to the
                            ///< input bounds, NOT filtered.
  kInvalidState,            ///< the state was not finite: nothing evaluated; u_safe = nominal clipped to the
                            ///< bounds (zero if the nominal is not finite either), NOT filtered.
  /// (With the backup check on.) The hard QP's answer was infeasible or failed the check: u_safe is the
  /// input nearest to the QP's (hard or relaxed) answer on the segment toward the backup manoeuvre whose
  /// trajectory the check verifies. The guarantee holds by the check, not by the HOCBF rows. Ranked
  /// between kOk and kRelaxed (severity()); appended so the wire codes of the others stay.
  kBackup = 8,
};

/// Rank of a status: the most severe condition of a step is its status.
inline int severity(SafetyStatus s) {
  if (s == SafetyStatus::kBackup) return 1;
  return s == SafetyStatus::kOk ? 0 : static_cast<int>(s) + 1;
}

/// What the backup check did at a step (SafetyResult::backup).
enum class BackupOutcome : int {
  kOff = 0,     ///< the check is not enabled (the paper's filter)
  kAnswer,      ///< the QP's answer is verified and applied
  kBlend,       ///< a blend of the QP's answer and the backup manoeuvre's input is verified and applied
  kManoeuvre,   ///< only the backup manoeuvre's own input is verified: it is applied
  kUnverified,  ///< not even the backup manoeuvre is verified from this state: its input is applied,
                ///< the guarantee does not hold (status kRelaxed)
  kNotRun,      ///< the step failed before the check (invalid state, QP failure)
  kCommitted,   ///< no candidate verified: the committed plan's next input is applied (verified when
                ///< the plan was, and the world is still the plan's)
};

constexpr int kNumBackupOutcomes = static_cast<int>(BackupOutcome::kCommitted) + 1;

inline const char* to_string(BackupOutcome o) {
  switch (o) {
    case BackupOutcome::kOff: return "off";
    case BackupOutcome::kAnswer: return "answer";
    case BackupOutcome::kBlend: return "blend";
    case BackupOutcome::kManoeuvre: return "manoeuvre";
    case BackupOutcome::kUnverified: return "unverified";
    case BackupOutcome::kNotRun: return "not_run";
    case BackupOutcome::kCommitted: return "committed";
  }
  return "unknown";
}

/// A short lower-case name of the status, for logs, LCM and Python.
inline const char* to_string(SafetyStatus s) {
  switch (s) {
    case SafetyStatus::kOk: return "ok";
    case SafetyStatus::kRelaxed: return "relaxed";
    case SafetyStatus::kInvalidNominal: return "invalid_nominal";
    case SafetyStatus::kInvalidObstacle: return "invalid_obstacle";
    case SafetyStatus::kTooManyObstacles: return "too_many_obstacles";
    case SafetyStatus::kRelativeDegreeMismatch: return "relative_degree_mismatch";
    case SafetyStatus::kQpFailure: return "qp_failure";
    case SafetyStatus::kInvalidState: return "invalid_state";
    case SafetyStatus::kBackup: return "backup";
  }
  return "unknown";
}

/// True when u_safe is the solution of a safety QP (hard or relaxed).
inline bool is_filtered(SafetyStatus s) { return s != SafetyStatus::kQpFailure && s != SafetyStatus::kInvalidState; }

enum class BarrierKind : int { kObstacle = 0, kStateLimit = 1 };

/// Which barrier a row is: stable across steps, so it can name a metric ("tractor[0]:obstacle[3]",
/// "psi_max:upper"; SafetyFilter::barrier_name formats it).
struct BarrierId {
  BarrierKind kind = BarrierKind::kObstacle;
  int spec = 0;       ///< index into config.points or config.state_limits
  int obstacle = -1;  ///< index into the caller's obstacle view (kObstacle)
  bool upper = true;  ///< side of a state limit (kStateLimit)

  friend bool operator==(const BarrierId& a, const BarrierId& b) {
    return a.kind == b.kind && a.spec == b.spec && a.obstacle == b.obstacle && a.upper == b.upper;
  }
};

/// One barrier at one step. Derivatives are along the drift (w = 0); m^j for j < r are therefore
/// input-independent; the constraint row is a·w <= b, i.e. m^r(w) = b − a·w >= 0.
template <int Nu, int MaxDegree>
struct BarrierDiagnostics {
  BarrierId id{};
  int degree = 0;                          ///< relative degree r
  double h = 0.0;                          ///< barrier value (< 0: already inside the safety distance)
  double derivatives[MaxDegree + 1] = {};  ///< h^(j), j = 0..r (h^(r) = L_f^r h); NaN above r
  double m[MaxDegree + 1] = {};            ///< m^j, j = 0..r−1 (NaN if undefined); m[r] = margin at w_safe
  Eigen::Matrix<double, 1, Nu> a = Eigen::Matrix<double, 1, Nu>::Zero();  ///< row: −L_g L_f^(r−1) h
  double b = 0.0;                                                         ///< L_f^r h + Σ_{j<r} c_j h^(j)
  double margin = 0.0;                                                    ///< b − a·w_safe (>= 0 when the row holds)
  double multiplier = 0.0;      ///< QP multiplier of the row (>= 0), in the row's own units
  double authority = 0.0;       ///< |L_g L_f^(r−1) h| (2-norm over the inputs)
  bool active = false;          ///< the row is in the QP's active set
  bool inside = false;          ///< h < 0
  bool in_level_sets = false;   ///< m^j >= 0 for every j < r (Theorem 2's condition)
  bool authority_lost = false;  ///< authority < config.authority_threshold
  bool degree_ok = true;        ///< no input below order r at this state
};

/// Everything one filter step returns. MaxBarriers = capacity·points + state-limit barriers.
template <int Nu, int MaxBarriers, int MaxDegree>
struct SafetyResult {
  using Input = Eigen::Matrix<double, Nu, 1>;
  using Barrier = BarrierDiagnostics<Nu, MaxDegree>;

  SafetyStatus status = SafetyStatus::kInvalidState;
  Input u_safe = Input::Zero();  ///< physical input to apply
  Input w_safe = Input::Zero();  ///< affine input of the QP (= u_safe for the MSTTR)
  Input w_nom = Input::Zero();   ///< affine nominal input the QP was given (0 if invalid)

  int num_barriers = 0;
  Barrier barriers[MaxBarriers];

  // QP
  QpStatus qp_status = QpStatus::kInvalidInput;  ///< of the last QP solved (relaxed if it was run)
  int qp_iterations = 0;                         ///< summed over the hard and (when run) relaxed solves
  int num_active_rows = 0;                       ///< barrier rows in the active set
  /// Barrier rows left out of the QP because every input within the bounds satisfies them (exact).
  int num_rows_dropped = 0;
  QpSide bound_side[Nu] = {};      ///< which input bounds are active at w_safe
  bool relaxed = false;            ///< the relaxed QP was used (guarantee does not hold)
  bool obstacles_relaxed = false;  ///< ... and the obstacle rows too, not only the state limits
  double slack = 0.0;              ///< the slack of the relaxed QP (normalised rows: a distance in w)

  // Flags over all barriers
  bool inside_safety_distance = false;  ///< some h < 0 (guarantee does not hold; the filter acts)
  bool authority_lost = false;          ///< some barrier has |L_g L_f^(r−1) h| below the threshold
  bool in_level_sets = true;            ///< every barrier satisfies m^j >= 0, j < r
  bool degree_ok = true;                ///< no barrier has an input below its order
  bool gains_theorem_backed = true;     ///< every gain polynomial has real negative roots
  bool nominal_invalid = false;
  int num_obstacles_used = 0;
  int num_obstacles_ignored = 0;  ///< over capacity
  int num_obstacles_invalid = 0;

  // Backup check (backup.hpp)
  BackupOutcome backup = BackupOutcome::kOff;
  /// λ of w = w_next + λ (w_qp − w_next) applied (1: the QP's answer, 0: the plan's or the manoeuvre's
  /// next input w_next).
  double backup_blend = 1.0;
  int backup_checks = 0;    ///< trajectories integrated at this step (at most two)
  int backup_plan_age = 0;  ///< periods since the applied plan was verified (0: at this step)
  /// The manoeuvre that follows the applied input in its plan: the stop a vehicle should brake by when
  /// no newer command comes (verified when guarantee_holds()).
  BackupManoeuvre backup_manoeuvre = BackupManoeuvre::kHoldSteering;
  BackupVerdict backup_rejected{};  ///< why the QP's answer was rejected (violation kNone: it was not)
  double backup_time = 0.0;         ///< [s] spent in the check, steady_clock

  double qp_time = 0.0;     ///< [s] spent in the QP solver(s), steady_clock
  double total_time = 0.0;  ///< [s] the whole step, steady_clock

  /// The safety guarantee of Theorem 2 covers this step: hard QP solved, theorem-backed gains,
  /// state inside every level set, no obstacle ignored.
  /// With the backup check on: the applied input's trajectory is verified (status kOk or kBackup).
  bool guarantee_holds() const {
    if (backup != BackupOutcome::kOff)
      return (status == SafetyStatus::kOk || status == SafetyStatus::kBackup) &&
             (backup == BackupOutcome::kAnswer || backup == BackupOutcome::kBlend ||
              backup == BackupOutcome::kManoeuvre || backup == BackupOutcome::kCommitted);
    return status == SafetyStatus::kOk && gains_theorem_backed && in_level_sets && !inside_safety_distance;
  }
};

}  // namespace mcbf
