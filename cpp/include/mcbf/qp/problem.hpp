#pragma once
// The dense strictly convex QP that the MPC and the safety filter hand to mcbf's solver, its
// settings, its status codes and the description of an active constraint.
//
//   minimise ½ zᵀ H z + gᵀ z   subject to   lb <= z <= ub,   l <= C z <= u
//
// Sizes are compile-time maxima (storage) with runtime counts; only the top-left
// num_vars × num_vars block of H, the first num_vars entries of g/lb/ub and the top-left
// num_rows × num_vars block of C (and the first num_rows entries of l/u) are read.

#include <Eigen/Core>

#include <cstdint>
#include <limits>

namespace mcbf {

/// Outcome of a QP solve. Every failure of a solve is one of these, never an exception.
enum class QpStatus : int {
  kOptimal = 0,       ///< KKT point found (to the tolerance); solution and multipliers valid.
  kInfeasible,        ///< The constraints have no common point (the dual is unbounded).
  kIterationLimit,    ///< max_iterations reached; the iterate is dual feasible, not primal feasible.
  kNumericalFailure,  ///< A non-finite value or a breakdown of the factorisation during the solve.
  kInvalidInput,      ///< Sizes out of range, non-finite data, lb > ub, l > u, NaN, H not positive definite.
};

/// A short lowercase name ("optimal", "infeasible", ...), for logs and the Python binding.
inline const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kIterationLimit: return "iteration_limit";
    case QpStatus::kNumericalFailure: return "numerical_failure";
    case QpStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

/// Solver settings. Checked when a QpSolver is constructed (std::invalid_argument on bad values).
struct QpSettings {
  /// Cap on add/drop steps of the active-set method: bounds the work of one solve.
  int max_iterations = 200;
  /// Primal feasibility tolerance on the normalised rows (|c| = 1), relative: a one-sided
  /// constraint nᵀz >= b counts as violated when b - nᵀz > tolerance·(1 + |b|). Also the
  /// relative gap below which l = u (or lb = ub) is treated as an equality.
  double tolerance = 1e-9;
  /// Start each solve from the previous optimal active set (when sizes are unchanged).
  bool warm_start = true;
};

/// The QP data. Defaults: H = I, g = 0, no bounds (±inf), no rows.
/// One-sided rows use ±inf in l or u; equalities are l = u (and lb = ub for a fixed variable).
template <int MaxVars, int MaxRows>
struct QpProblem {
  static_assert(MaxVars >= 1, "a QP needs at least one variable");
  static_assert(MaxRows >= 0, "MaxRows must be non-negative");
  static constexpr int kMaxVars = MaxVars;
  static constexpr int kMaxRows = MaxRows;

  int num_vars = MaxVars;
  int num_rows = 0;
  Eigen::Matrix<double, MaxVars, MaxVars> H = Eigen::Matrix<double, MaxVars, MaxVars>::Identity();
  Eigen::Matrix<double, MaxVars, 1> g = Eigen::Matrix<double, MaxVars, 1>::Zero();
  Eigen::Matrix<double, MaxVars, 1> lb =
      Eigen::Matrix<double, MaxVars, 1>::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Matrix<double, MaxVars, 1> ub =
      Eigen::Matrix<double, MaxVars, 1>::Constant(std::numeric_limits<double>::infinity());
  Eigen::Matrix<double, MaxRows, MaxVars> C = Eigen::Matrix<double, MaxRows, MaxVars>::Zero();
  Eigen::Matrix<double, MaxRows, 1> l =
      Eigen::Matrix<double, MaxRows, 1>::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Matrix<double, MaxRows, 1> u =
      Eigen::Matrix<double, MaxRows, 1>::Constant(std::numeric_limits<double>::infinity());
};

/// Which side of a bound or row is active at the solution.
enum class QpSide : std::int8_t {
  kInactive = 0,
  kLower = -1,    ///< z_i = lb_i, or C_j z = l_j (multiplier <= 0)
  kUpper = 1,     ///< z_i = ub_i, or C_j z = u_j (multiplier >= 0)
  kEquality = 2,  ///< lb = ub or l = u (multiplier of either sign)
};

/// Whether an active constraint is a variable bound or a row of C.
enum class QpConstraintKind : std::int8_t { kBound = 0, kRow = 1 };

/// One member of the active (working) set: bound `index` or row `index`, and its side.
struct QpActiveConstraint {
  QpConstraintKind kind = QpConstraintKind::kBound;
  int index = -1;
  QpSide side = QpSide::kInactive;
};

}  // namespace mcbf
