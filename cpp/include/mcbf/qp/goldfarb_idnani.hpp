#pragma once
// QpSolver: the Goldfarb–Idnani dual active-set method (Math. Programming 27, 1983) for the
// dense strictly convex QP of qp/problem.hpp, on fixed-size Eigen storage.
//
// Why this method: it starts from the unconstrained minimum, needs no feasible point, adds
// one violated constraint at a time while keeping the iterate optimal for the constraints added
// so far (dual feasible), so the objective rises monotonically and infeasibility shows up as an
// unbounded dual step. Bounds and two-sided rows are handled as pairs of one-sided constraints
// nᵀz >= b with n = ±c, without doubling storage. The factorisation is updated, never
// recomputed, when a constraint enters (one Householder reflection) or leaves (Givens
// rotations restoring the triangle) the active set, O(n²) per step: with H = L Lᵀ, the method
// keeps J = L⁻ᵀ Q and an upper-triangular R with Jᵀ N_A = [R; 0], N_A the active normals.
// C is read in place (never copied); its rows are scaled to unit norm on the fly.
//
// Warm start, and what it buys: the previous active set is re-added (factorisation only, no
// iterate updates), x and the multipliers are solved for on that set, the members with a
// negative multiplier are dropped, and the dual method continues. It saves the violation scans
// and step computations of the constraints that stay active; with few active constraints (the
// MPC's usual case) it is neutral, see tools/bench_qp.py.
//
// Robustness: rows are normalised internally (|c_j| = 1) so that violations and tolerances mean
// the same for every row; all-zero rows are ignored when 0 ∈ [l, u] and reported infeasible
// otherwise; equalities (l = u, lb = ub) enter first and are never dropped, a linearly
// dependent equality is skipped when consistent and reported infeasible when not; a violated
// constraint that is linearly dependent on the active set triggers pure dual steps (the
// classical GI rule) and, when no active multiplier can decrease, infeasibility.
//
// Real time: all storage is inside the object; solve() does not allocate; the number of
// add/drop steps is capped by QpSettings::max_iterations, each costs O(n² + n·m).

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "mcbf/qp/factorization.hpp"
#include "mcbf/qp/problem.hpp"

namespace mcbf {

/// Fixed-size dense QP solver (Goldfarb–Idnani). MaxVars >= 1 variables, MaxRows >= 0 rows.
///
/// Multiplier convention (that of OSQP and DAQP): at the solution
///   H z + g + y_bounds + Cᵀ y_rows = 0,
/// with y >= 0 where the upper side (ub, u) is active, y <= 0 where the lower side is active,
/// y = 0 where inactive, any sign for equalities.
///
/// Warm start: after an optimal solve the active set is kept; the next solve with the same
/// num_vars/num_rows and warm_start = true first adds those constraints (as if they were
/// equalities), drops those whose multiplier comes out negative, and continues the dual method
/// from there. Exactness does not depend on the guess.
template <int MaxVars, int MaxRows>
class QpSolver {
  static_assert(MaxVars >= 1, "a QP needs at least one variable");
  static_assert(MaxRows >= 0, "MaxRows must be non-negative");

 public:
  static constexpr int kMaxVars = MaxVars;
  static constexpr int kMaxRows = MaxRows;
  static constexpr int kMaxConstraints = MaxVars + MaxRows;
  using Problem = QpProblem<MaxVars, MaxRows>;
  using Factorization = QpFactorization<MaxVars>;
  using VarVector = Eigen::Matrix<double, MaxVars, 1>;
  using RowVector = Eigen::Matrix<double, MaxRows, 1>;

  /// Throws std::invalid_argument naming the setting when max_iterations < 1 or tolerance is
  /// not a finite positive number.
  explicit QpSolver(const QpSettings& settings = {}) { set_settings(settings); }

  /// Replaces the settings (same checks as the constructor). Not for the control step.
  void set_settings(const QpSettings& settings) {
    if (settings.max_iterations < 1)
      throw std::invalid_argument("QpSettings.max_iterations = " + std::to_string(settings.max_iterations) +
                                  ": expected >= 1");
    if (!(settings.tolerance > 0.0) || !std::isfinite(settings.tolerance))
      throw std::invalid_argument("QpSettings.tolerance = " + std::to_string(settings.tolerance) +
                                  ": expected a finite number > 0");
    settings_ = settings;
  }
  const QpSettings& settings() const { return settings_; }

  /// Solves the problem, factorising problem.H. Allocation-free, bounded.
  QpStatus solve(const Problem& problem) {
    if (problem.num_vars < 1 || problem.num_vars > MaxVars ||
        !own_factorization_.compute(problem.H, problem.num_vars)) {
      begin_failed_solve(problem);
      return status_ = QpStatus::kInvalidInput;
    }
    return solve(problem, own_factorization_);
  }

  /// Solves the problem with a factorisation of its H computed earlier (problem.H is not read;
  /// the objective is evaluated with the factor). kInvalidInput when the factorisation is not
  /// valid or its size differs from problem.num_vars. Allocation-free, bounded.
  QpStatus solve(const Problem& problem, const Factorization& factorization) {
    status_ = run(problem, factorization);
    if (status_ == QpStatus::kOptimal) {
      remember_active_set();
    } else {
      warm_count_ = 0;
    }
    return status_;
  }

  /// The last solve's status.
  QpStatus status() const { return status_; }
  /// The solution (first num_vars entries). After a failure: the last iterate (or zero).
  const VarVector& solution() const { return x_; }
  /// ½ zᵀHz + gᵀz at solution().
  double objective() const { return objective_; }
  /// Add/drop steps taken by the last solve.
  int iterations() const { return iterations_; }
  /// Multipliers of the bounds (first num_vars entries), sign convention above.
  const VarVector& bound_multipliers() const { return y_bounds_; }
  /// Multipliers of the rows of C (first num_rows entries), sign convention above.
  const RowVector& row_multipliers() const { return y_rows_; }
  /// Side of bound i at the solution (kEquality for lb = ub).
  QpSide bound_side(int i) const { return side_[i]; }
  /// Side of row j at the solution (kEquality for l = u).
  QpSide row_side(int j) const { return side_[MaxVars + j]; }
  /// Size of the active (working) set: linearly independent constraints holding with equality
  /// and carrying the multipliers.
  int num_active() const { return q_; }
  /// Member k of the active set, 0 <= k < num_active().
  QpActiveConstraint active(int k) const {
    QpActiveConstraint a;
    const int id = act_id_[k];
    a.kind = id < n_ ? QpConstraintKind::kBound : QpConstraintKind::kRow;
    a.index = id < n_ ? id : id - n_;
    a.side = k < meq_ ? QpSide::kEquality : (act_sign_[k] > 0 ? QpSide::kLower : QpSide::kUpper);
    return a;
  }
  /// After kInfeasible: the constraint that could not be added (index -1 if none).
  QpActiveConstraint blocking_constraint() const { return blocking_; }
  /// Forget the active set kept for warm starting.
  void reset_warm_start() { warm_count_ = 0; }

 private:
  // Internal constraint states (per unified index: bounds 0..n-1, rows n..n+m-1).
  enum State : std::int8_t { kFree = 0, kActive = 1, kEqualityPending = 2, kIgnored = 3 };
  // A violated constraint whose transformed normal has an orthogonal part below this fraction
  // of its norm is treated as linearly dependent on the active set. Far above round-off, far
  // below any angle between distinct constraints of a well-posed problem.
  static constexpr double kDependentTolerance = 1e-10;

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // Internal row storage is at least one column: Eigen's zero-sized blocks do not all compile.
  static constexpr int kRowStorage = MaxRows > 0 ? MaxRows : 1;
  using RowWork = Eigen::Matrix<double, kRowStorage, 1>;

  // ---- problem access in normalised form: constraint id with sign s means s·nᵀz >= s·bound ----
  double lower_of(int id) const { return id < n_ ? lb_[id] : lo_[id - n_]; }
  double upper_of(int id) const { return id < n_ ? ub_[id] : hi_[id - n_]; }
  // Rows are normalised on the fly (C itself is read in place, never copied): row j's unit
  // normal is C_j·row_scale_j, its bounds lo_j, hi_j.
  double value_of(int id) const {
    if constexpr (MaxRows > 0) {
      if (id >= n_) {
        const int j = id - n_;
        return row_scale_[j] * problem_->C.row(j).head(n_).dot(x_.head(n_));
      }
    }
    return x_[id];
  }

  // d = Jᵀ (sign·n_id): a bound's normal is a unit vector, so d is a row of J.
  void transformed_normal(int id, int sign) {
    if (id < n_) {
      for (int j = 0; j < n_; ++j) d_[j] = sign * J_(id, j);
    } else if constexpr (MaxRows > 0) {
      const int row = id - n_;
      const double scale = sign * row_scale_[row];
      for (int i = 0; i < n_; ++i) c_[i] = scale * problem_->C(row, i);  // contiguous copy of the row
      for (int j = 0; j < n_; ++j) d_[j] = J_.col(j).head(n_).dot(c_.head(n_));
    }
  }

  void begin_failed_solve(const Problem& problem) {
    const int n = problem.num_vars >= 1 && problem.num_vars <= MaxVars ? problem.num_vars : 0;
    n_ = n;
    m_ = problem.num_rows >= 0 && problem.num_rows <= MaxRows ? problem.num_rows : 0;
    reset_outputs();
    warm_count_ = 0;
  }

  void reset_outputs() {
    iterations_ = 0;
    q_ = 0;
    meq_ = 0;
    objective_ = std::numeric_limits<double>::quiet_NaN();
    x_.setZero();
    y_bounds_.setZero();
    y_rows_.setZero();
    side_.fill(QpSide::kInactive);
    blocking_ = QpActiveConstraint{};
  }

  static bool bad_bounds(double lo, double hi) {
    return std::isnan(lo) || std::isnan(hi) || lo > hi || lo == kInf || hi == -kInf;
  }

  // Validation, normalisation, set-up of the initial (unconstrained) iterate.
  QpStatus prepare(const Problem& p, const Factorization& f) {
    n_ = p.num_vars;
    m_ = p.num_rows;
    reset_outputs();
    if (n_ < 1 || n_ > MaxVars || m_ < 0 || m_ > MaxRows) {
      n_ = 0;
      m_ = 0;
      return QpStatus::kInvalidInput;
    }
    if (!f.valid() || f.size() != n_) return QpStatus::kInvalidInput;
    const double tol = settings_.tolerance;
    for (int i = 0; i < n_; ++i) {
      if (!std::isfinite(p.g[i]) || bad_bounds(p.lb[i], p.ub[i])) return QpStatus::kInvalidInput;
      lb_[i] = p.lb[i];
      ub_[i] = p.ub[i];
      state_[i] = is_equality(lb_[i], ub_[i], tol) ? kEqualityPending : kFree;
    }
    bool zero_row_infeasible = false;
    int zero_row = -1;
    if constexpr (MaxRows > 0) {
      // Row norms for all rows at once (vectorised); a non-finite entry of C makes its row's
      // squared norm non-finite, which is how C is validated.
      s_.head(m_) = p.C.topLeftCorner(m_, n_).rowwise().squaredNorm();
      row_scale_.head(m_) = s_.head(m_).cwiseSqrt().cwiseInverse();
    }
    for (int j = 0; j < m_; ++j) {
      if (bad_bounds(p.l[j], p.u[j]) || !std::isfinite(s_[j])) return QpStatus::kInvalidInput;
      const int id = n_ + j;
      if (!(s_[j] > 0.0)) {
        // 0 ∈ [l, u] (to the tolerance) makes an all-zero row void; otherwise no z satisfies it.
        if (p.l[j] > tol || p.u[j] < -tol) {
          zero_row_infeasible = true;
          if (zero_row < 0) zero_row = j;
        }
        state_[id] = kIgnored;
        row_scale_[j] = 0.0;
        continue;
      }
      lo_[j] = p.l[j] * row_scale_[j];
      hi_[j] = p.u[j] * row_scale_[j];
      state_[id] = is_equality(lo_[j], hi_[j], tol) ? kEqualityPending : kFree;
    }
    if (zero_row_infeasible) {
      blocking_ = QpActiveConstraint{QpConstraintKind::kRow, zero_row, QpSide::kInactive};
      return QpStatus::kInfeasible;
    }
    // J = L⁻ᵀ and the unconstrained minimum x = -H⁻¹g = -J Jᵀ g.
    // J0 is upper triangular: column j has j + 1 leading entries.
    const auto& J0 = f.J0();
    J_.topLeftCorner(n_, n_) = J0.topLeftCorner(n_, n_);
    g_.head(n_) = p.g.head(n_);
    for (int j = 0; j < n_; ++j) w_[j] = -J0.col(j).head(j + 1).dot(g_.head(j + 1));
    x_.head(n_).setZero();
    for (int j = 0; j < n_; ++j) x_.head(j + 1) += w_[j] * J0.col(j).head(j + 1);
    return QpStatus::kOptimal;
  }

  static bool is_equality(double lo, double hi, double tol) {
    return std::isfinite(lo) && std::isfinite(hi) && hi - lo <= tol * (1.0 + std::fmax(std::fabs(lo), std::fabs(hi)));
  }

  // Adds d (= Jᵀ n of the entering constraint) to the factorisation: one Householder
  // reflection P on J's null-space columns J2 = J(:, q..n) maps d2 = d[q..n) onto α·e_0, so
  // J2 ← J2 P and R gains column q = [d[0..q); α]. One reflection costs 2·n·(n−q) flops and
  // a single square root, against n−q dependent rotations. z = J2 d2, when the caller has it,
  // gives J2 v without another product.
  void add_to_factorization(const VarVector* z) {
    const int len = n_ - q_;
    if (len > 1) {
      double tail2 = 0.0;
      for (int j = q_ + 1; j < n_; ++j) tail2 += d_[j] * d_[j];
      if (tail2 > 0.0) {
        const double d0 = d_[q_];
        const double norm = std::sqrt(d0 * d0 + tail2);
        const double alpha = d0 >= 0.0 ? -norm : norm;    // reflect away from d0: no cancellation
        const double v0 = d0 - alpha;                     // v = d2 − α e_0
        const double tau = 1.0 / (norm * std::fabs(v0));  // 2 / vᵀv, vᵀv = 2·norm·|v0|
        // w = J2 v
        if (z != nullptr) {
          w_.head(n_) = z->head(n_) - alpha * J_.col(q_).head(n_);
        } else {
          w_.head(n_) = v0 * J_.col(q_).head(n_);
          for (int j = q_ + 1; j < n_; ++j) w_.head(n_) += d_[j] * J_.col(j).head(n_);
        }
        J_.col(q_).head(n_) -= (tau * v0) * w_.head(n_);
        for (int j = q_ + 1; j < n_; ++j) J_.col(j).head(n_) -= (tau * d_[j]) * w_.head(n_);
        d_[q_] = alpha;
        for (int j = q_ + 1; j < n_; ++j) d_[j] = 0.0;
      }
    }
    for (int i = 0; i <= q_; ++i) R_(i, q_) = d_[i];
  }

  void push_active(int id, int sign, double b, double multiplier, const VarVector* z = nullptr) {
    add_to_factorization(z);
    act_id_[q_] = id;
    act_sign_[q_] = static_cast<std::int8_t>(sign);
    act_b_[q_] = b;
    u_[q_] = multiplier;
    ++q_;
    state_[id] = kActive;
  }

  // Removes active member k: shifts R's columns left, restores the triangle with Givens
  // rotations on rows (k, k+1), (k+1, k+2), ... and applies them to J's columns.
  void drop_active(int k) {
    state_[act_id_[k]] = kFree;
    for (int c = k; c + 1 < q_; ++c) {
      for (int i = 0; i <= c + 1; ++i) R_(i, c) = R_(i, c + 1);
      act_id_[c] = act_id_[c + 1];
      act_sign_[c] = act_sign_[c + 1];
      act_b_[c] = act_b_[c + 1];
      u_[c] = u_[c + 1];
    }
    --q_;
    for (int c = k; c < q_; ++c) {
      const double a = R_(c, c);
      const double b = R_(c + 1, c);
      if (b == 0.0) continue;
      const double h = std::sqrt(a * a + b * b);  // R ~ H^-1/2 · unit normals: far from overflow
      const double cs = a / h;
      const double sn = b / h;
      R_(c, c) = h;
      R_(c + 1, c) = 0.0;
      for (int col = c + 1; col < q_; ++col) {
        const double p = R_(c, col);
        const double r = R_(c + 1, col);
        R_(c, col) = cs * p + sn * r;
        R_(c + 1, col) = -sn * p + cs * r;
      }
      for (int i = 0; i < n_; ++i) {
        const double p = J_(i, c);
        const double r = J_(i, c + 1);
        J_(i, c) = cs * p + sn * r;
        J_(i, c + 1) = -sn * p + cs * r;
      }
    }
  }

  // x and u from the active set alone: the minimiser of the QP with the active constraints as
  // equalities, x = J1 R⁻ᵀ b − J2 J2ᵀ g, u = R⁻¹ (R⁻ᵀ b + J1ᵀ g). Removes drift of the
  // incremental updates, and is how a warm-start guess becomes an iterate.
  void solve_on_active_set() {
    for (int i = 0; i < q_; ++i) {  // w1 = R⁻ᵀ b (forward substitution with Rᵀ)
      double s = act_b_[i];
      for (int k = 0; k < i; ++k) s -= R_(k, i) * w_[k];
      w_[i] = s / R_(i, i);
    }
    for (int j = q_; j < n_; ++j) w_[j] = -J_.col(j).head(n_).dot(g_.head(n_));
    x_.head(n_).noalias() = J_.topLeftCorner(n_, n_) * w_.head(n_);
    for (int i = 0; i < q_; ++i) r_[i] = w_[i] + J_.col(i).head(n_).dot(g_.head(n_));
    for (int i = q_ - 1; i >= 0; --i) {  // u = R⁻¹ r (back substitution)
      double s = r_[i];
      for (int k = i + 1; k < q_; ++k) s -= R_(i, k) * u_[k];
      u_[i] = s / R_(i, i);
    }
  }

  // The equalities enter first (their normals only; x is computed once afterwards).
  void add_equalities() {
    for (int id = 0; id < n_ + m_; ++id) {
      if (state_[id] != kEqualityPending) continue;
      const double b = 0.5 * (lower_of(id) + upper_of(id));
      transformed_normal(id, +1);
      if (is_dependent()) continue;  // stays pending: checked for consistency below
      push_active(id, +1, b, 0.0);
    }
    meq_ = q_;
  }

  // The previous optimal active set, added as equalities, then pruned to non-negative
  // multipliers: the result is optimal for its own constraints, a valid dual start.
  void add_warm_start() {
    for (int k = 0; k < warm_count_ && q_ < n_; ++k) {
      const int id = warm_id_[k];
      const int sign = warm_sign_[k];  // NOLINT(bugprone-signed-char-misuse): a small int (+1 / -1), not a character
      if (id >= n_ + m_ || state_[id] != kFree) continue;
      const double b = sign > 0 ? lower_of(id) : -upper_of(id);
      if (!std::isfinite(b)) continue;
      transformed_normal(id, sign);
      if (is_dependent()) continue;
      push_active(id, sign, b, 0.0);
    }
  }

  bool is_dependent() const {
    double all = 0.0, orth = 0.0;
    for (int j = 0; j < q_; ++j) all += d_[j] * d_[j];
    for (int j = q_; j < n_; ++j) orth += d_[j] * d_[j];
    all += orth;
    return !(orth > kDependentTolerance * kDependentTolerance * all);
  }

  // The most violated inactive one-sided constraint: id and sign (+1 lower, −1 upper) and its
  // residual s = sign·nᵀx − b < 0. Returns false when every constraint holds to the tolerance.
  bool most_violated(int& best_id, int& best_sign, double& best_residual) {
    const double tol = settings_.tolerance;
    double worst = 0.0;
    best_id = -1;
    // Row values for all rows at once (one matrix-vector product), then one pass of compares.
    if constexpr (MaxRows > 0) {
      s_.head(m_).noalias() = problem_->C.topLeftCorner(m_, n_) * x_.head(n_);
      s_.head(m_).array() *= row_scale_.head(m_).array();
    }
    auto check = [&](int id, double v, double lo, double hi) {
      const double below = lo - v;  // > 0: lower side violated
      const double above = v - hi;  // > 0: upper side violated
      if (below > worst && below > tol * (1.0 + std::fabs(lo))) {
        worst = below;
        best_id = id;
        best_sign = +1;
      } else if (above > worst && above > tol * (1.0 + std::fabs(hi))) {
        worst = above;
        best_id = id;
        best_sign = -1;
      }
    };
    for (int i = 0; i < n_; ++i)
      if (state_[i] == kFree) check(i, x_[i], lb_[i], ub_[i]);
    for (int j = 0; j < m_; ++j)
      if (state_[n_ + j] == kFree) check(n_ + j, s_[j], lo_[j], hi_[j]);
    best_residual = -worst;
    return best_id >= 0;
  }

  QpStatus run(const Problem& p, const Factorization& f) {
    problem_ = &p;
    QpStatus st = prepare(p, f);
    if (st != QpStatus::kOptimal) return finish_failed(st);
    add_equalities();
    const bool warm = settings_.warm_start && warm_count_ > 0 && warm_n_ == n_ && warm_m_ == m_;
    if (warm) add_warm_start();
    if (q_ > 0) {
      solve_on_active_set();
      // Prune the warm-start guesses with negative multipliers, most negative first.
      for (;;) {
        int worst = -1;
        double worst_u = 0.0;
        for (int k = meq_; k < q_; ++k)
          if (u_[k] < worst_u) {
            worst_u = u_[k];
            worst = k;
          }
        if (worst < 0) break;
        drop_active(worst);
        solve_on_active_set();
      }
      if (!x_.head(n_).allFinite()) return finish_failed(QpStatus::kNumericalFailure);
    }
    // Dependent equalities must hold at the point that satisfies the independent ones.
    const double tol = settings_.tolerance;
    for (int id = 0; id < n_ + m_; ++id) {
      if (state_[id] != kEqualityPending) continue;
      const double b = 0.5 * (lower_of(id) + upper_of(id));
      if (std::fabs(value_of(id) - b) > 10.0 * tol * (1.0 + std::fabs(b))) {
        blocking_ = describe(id, QpSide::kEquality);
        return finish_failed(QpStatus::kInfeasible);
      }
    }

    // ---- the dual method ----
    int id = -1, sign = 0;
    double residual = 0.0;
    while (most_violated(id, sign, residual)) {
      const double b = sign > 0 ? lower_of(id) : -upper_of(id);
      double u_new = 0.0;  // multiplier of the entering constraint, accumulated over partial steps
      for (;;) {
        if (iterations_ >= settings_.max_iterations) return finish_failed(QpStatus::kIterationLimit);
        ++iterations_;
        transformed_normal(id, sign);
        // Primal direction z = J2 d2 (in the null space of the active normals) and dual
        // direction r = R⁻¹ d1.
        double orth = 0.0, all = 0.0;
        for (int j = 0; j < q_; ++j) all += d_[j] * d_[j];
        for (int j = q_; j < n_; ++j) orth += d_[j] * d_[j];
        all += orth;
        const bool dependent = !(orth > kDependentTolerance * kDependentTolerance * all);
        for (int i = q_ - 1; i >= 0; --i) {
          double s = d_[i];
          for (int k = i + 1; k < q_; ++k) s -= R_(i, k) * r_[k];
          r_[i] = s / R_(i, i);
        }
        // Dual step length t1: the largest step keeping the active inequality multipliers >= 0.
        double t1 = kInf;
        int leaving = -1;
        for (int k = meq_; k < q_; ++k) {
          if (r_[k] > 0.0) {
            const double t = u_[k] / r_[k];
            if (t < t1) {
              t1 = t;
              leaving = k;
            }
          }
        }
        // Primal step length t2: the step onto the entering constraint.
        const double t2 = dependent ? kInf : -residual / orth;
        if (t1 == kInf && t2 == kInf) {
          blocking_ = describe(id, sign > 0 ? QpSide::kLower : QpSide::kUpper);
          return finish_failed(QpStatus::kInfeasible);
        }
        const double t = t2 <= t1 ? t2 : t1;
        if (!dependent) {
          z_.head(n_).setZero();
          for (int j = q_; j < n_; ++j) z_.head(n_) += d_[j] * J_.col(j).head(n_);
          x_.head(n_) += t * z_.head(n_);
        }
        for (int k = 0; k < q_; ++k) u_[k] -= t * r_[k];
        u_new += t;
        if (t2 <= t1) {  // full step: the constraint is satisfied and joins the active set
          push_active(id, sign, b, u_new, &z_);
          break;
        }
        // Partial step: a multiplier reached zero; drop that constraint and try again.
        u_[leaving] = 0.0;
        drop_active(leaving);
        residual = sign * value_of(id) - b;
        if (!std::isfinite(residual)) return finish_failed(QpStatus::kNumericalFailure);
        if (residual >= 0.0) {
          // Round-off made the step land on the constraint: it joins if independent.
          transformed_normal(id, sign);
          if (!is_dependent()) push_active(id, sign, b, u_new);
          break;
        }
      }
      if (!x_.head(n_).allFinite()) return finish_failed(QpStatus::kNumericalFailure);
    }

    if (q_ > 0) solve_on_active_set();
    if (!x_.head(n_).allFinite() || !u_.head(q_).allFinite()) return finish_failed(QpStatus::kNumericalFailure);
    write_outputs(p, f);
    return QpStatus::kOptimal;
  }

  QpActiveConstraint describe(int id, QpSide side) const {
    QpActiveConstraint a;
    a.kind = id < n_ ? QpConstraintKind::kBound : QpConstraintKind::kRow;
    a.index = id < n_ ? id : id - n_;
    a.side = side;
    return a;
  }

  QpStatus finish_failed(QpStatus st) {
    // Keep the iterate (useful to a caller that wants the last dual-feasible point) but no
    // multipliers or objective that could be mistaken for a solution.
    if (n_ > 0 && !x_.head(n_).allFinite()) x_.head(n_).setZero();
    y_bounds_.setZero();
    y_rows_.setZero();
    side_.fill(QpSide::kInactive);
    objective_ = std::numeric_limits<double>::quiet_NaN();
    return st;
  }

  void write_outputs(const Problem& p, const Factorization& f) {
    // Objective with the factor, ½|Ux|² + gᵀx, so that H is never read when a factorisation
    // is reused.
    const auto& U = f.U();
    w_.head(n_).setZero();
    for (int k = 0; k < n_; ++k) w_.head(k + 1) += x_[k] * U.col(k).head(k + 1);
    objective_ = 0.5 * w_.head(n_).squaredNorm() + p.g.head(n_).dot(x_.head(n_));
    for (int id = 0; id < n_ + m_; ++id)
      if (state_[id] == kEqualityPending) side_[slot(id)] = QpSide::kEquality;
    for (int k = 0; k < q_; ++k) {
      const int id = act_id_[k];
      const double scale = id < n_ ? 1.0 : row_scale_[id - n_];
      // An inequality multiplier is >= 0 by construction; the final re-solve on the active set
      // can leave -1e-17 where the true value is 0, which would flip the reported side.
      const double uk = k < meq_ ? u_[k] : std::fmax(u_[k], 0.0);
      // Hx + g = Σ u_k sign_k n_k, n_k = c_k·scale  ⇒  y = −sign·u·scale.
      const double y = -act_sign_[k] * uk * scale;
      if (id < n_) y_bounds_[id] = y;
      else y_rows_[id - n_] = y;
      side_[slot(id)] = k < meq_ ? QpSide::kEquality : (act_sign_[k] > 0 ? QpSide::kLower : QpSide::kUpper);
    }
  }

  int slot(int id) const { return id < n_ ? id : MaxVars + (id - n_); }

  void remember_active_set() {
    warm_count_ = 0;
    for (int k = meq_; k < q_; ++k) {
      warm_id_[warm_count_] = act_id_[k];
      warm_sign_[warm_count_] = act_sign_[k];
      ++warm_count_;
    }
    warm_n_ = n_;
    warm_m_ = m_;
  }

  QpSettings settings_;
  Factorization own_factorization_;

  // Problem in normalised form.
  int n_ = 0, m_ = 0;
  const Problem* problem_ = nullptr;  // the problem being solved (valid during run() only)
  RowWork lo_ = RowWork::Zero(), hi_ = RowWork::Zero(), row_scale_ = RowWork::Zero(), s_ = RowWork::Zero();
  VarVector lb_ = VarVector::Zero(), ub_ = VarVector::Zero(), g_ = VarVector::Zero();
  std::array<std::int8_t, kMaxConstraints> state_{};

  // Goldfarb–Idnani state.
  Eigen::Matrix<double, MaxVars, MaxVars> J_ = Eigen::Matrix<double, MaxVars, MaxVars>::Zero();
  Eigen::Matrix<double, MaxVars, MaxVars> R_ = Eigen::Matrix<double, MaxVars, MaxVars>::Zero();
  VarVector x_ = VarVector::Zero(), d_ = VarVector::Zero(), z_ = VarVector::Zero(), r_ = VarVector::Zero(),
            u_ = VarVector::Zero(), w_ = VarVector::Zero(), c_ = VarVector::Zero(), act_b_ = VarVector::Zero();
  std::array<int, MaxVars> act_id_{};
  std::array<std::int8_t, MaxVars> act_sign_{};
  int q_ = 0, meq_ = 0;

  // Outputs.
  QpStatus status_ = QpStatus::kInvalidInput;
  double objective_ = std::numeric_limits<double>::quiet_NaN();
  int iterations_ = 0;
  VarVector y_bounds_ = VarVector::Zero();
  RowVector y_rows_ = RowVector::Zero();
  std::array<QpSide, kMaxConstraints> side_{};
  QpActiveConstraint blocking_{};

  // Warm start: the previous optimal inequality active set.
  std::array<int, MaxVars> warm_id_{};
  std::array<std::int8_t, MaxVars> warm_sign_{};
  int warm_count_ = 0, warm_n_ = -1, warm_m_ = -1;
};

}  // namespace mcbf
