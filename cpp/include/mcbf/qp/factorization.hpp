#pragma once
// The Cholesky factorisation of a QP's Hessian, kept apart from the solver so that a caller
// whose H is constant between solves (the safety filter's H is a constant diagonal, the MPC's
// condensed Hessian is constant for a fixed weighting) factorises it once and reuses it:
// QpSolver::solve(problem, factorization).

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace mcbf {

/// H = Uᵀ U (U = Lᵀ upper triangular, the Cholesky factor) of the symmetric part ½(H + Hᵀ)
/// of the top-left n×n block of an H, plus J0 = U⁻¹ = L⁻ᵀ (upper triangular), the starting
/// basis of the Goldfarb–Idnani method. compute() is allocation-free, O(n³/3).
template <int MaxVars>
class QpFactorization {
 public:
  using Matrix = Eigen::Matrix<double, MaxVars, MaxVars>;

  QpFactorization() = default;

  /// Factorises the symmetric part of H(0:n, 0:n). Returns false (and valid() is false) when
  /// n is out of [1, MaxVars], an entry is not finite, or H is not positive definite (a
  /// Cholesky pivot below n·eps·max|H_ii|, i.e. numerically singular).
  bool compute(const Matrix& H, int n) {
    valid_ = false;
    n_ = 0;
    if (n < 1 || n > MaxVars) return false;
    // The full size (the MPC's every step) with its loop bounds known to the compiler, which then
    // unrolls and vectorises them; a smaller n with run-time bounds.
    return n == MaxVars ? factorise<MaxVars>(H, n) : factorise<0>(H, n);
  }

  bool valid() const { return valid_; }
  /// The factorised size n (0 when not valid).
  int size() const { return n_; }
  /// Upper-triangular U = Lᵀ with H = Uᵀ U (top-left n×n block meaningful).
  const Matrix& U() const { return U_; }
  /// Upper-triangular U⁻¹ = L⁻ᵀ (top-left n×n block meaningful).
  const Matrix& J0() const { return J0_; }

 private:
  template <int Fixed>
  bool factorise(const Matrix& H, int n_runtime) {
    const int n = Fixed > 0 ? Fixed : n_runtime;
    const auto Hn = H.topLeftCorner(n, n);
    if (!std::isfinite(Hn.sum())) return false;  // any inf or NaN (or an absurd 1e308 overflow)
    const double max_diag = Hn.diagonal().cwiseAbs().maxCoeff();
    if (!(max_diag > 0.0)) return false;
    const double pivot_floor = n * std::numeric_limits<double>::epsilon() * max_diag;
    // Right-looking Cholesky on the lower triangle, every update an axpy down a contiguous
    // column (auto-vectorised, no reductions); a skew part of H does not change zᵀHz, so only
    // ½(H + Hᵀ) is used.
    for (int j = 0; j < n; ++j) {
      L_(j, j) = H(j, j);
      for (int i = j + 1; i < n; ++i) L_(i, j) = 0.5 * (H(i, j) + H(j, i));
    }
    for (int k = 0; k < n; ++k) {
      const double diag = L_(k, k);
      if (!(diag > pivot_floor)) return false;
      const double lkk = std::sqrt(diag);
      const double inv = 1.0 / lkk;
      inverse_diagonal_[k] = inv;
      double* ck = &L_(0, k);
      ck[k] = lkk;
      for (int i = k + 1; i < n; ++i) ck[i] *= inv;
      for (int j = k + 1; j < n; ++j) {
        double* cj = &L_(0, j);
        const double ljk = ck[j];
        for (int i = j; i < n; ++i) cj[i] -= ljk * ck[i];
      }
    }
    // J0 = L⁻ᵀ: column i of L⁻¹ by forward substitution in axpy form, stored as row i of J0. The
    // pivots' reciprocals from the factorisation: a multiplication where a division stood, n²/2 times.
    for (int i = 0; i < n; ++i) {
      double* x = &tmp_[0];
      for (int r = 0; r < n; ++r) x[r] = 0.0;
      x[i] = 1.0;
      for (int r = i; r < n; ++r) {
        const double* cr = &L_(0, r);
        const double xr = x[r] * inverse_diagonal_[r];
        x[r] = xr;
        for (int t = r + 1; t < n; ++t) x[t] -= xr * cr[t];
      }
      for (int r = 0; r < i; ++r) J0_(i, r) = 0.0;
      for (int r = i; r < n; ++r) J0_(i, r) = x[r];
    }
    // U = Lᵀ, for the objective ½|Ux|².
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) U_(i, j) = i <= j ? L_(j, i) : 0.0;
    n_ = n;
    valid_ = true;
    return true;
  }

  Matrix L_ = Matrix::Zero();
  Matrix U_ = Matrix::Zero();
  Eigen::Matrix<double, MaxVars, 1> tmp_ = Eigen::Matrix<double, MaxVars, 1>::Zero();
  Eigen::Matrix<double, MaxVars, 1> inverse_diagonal_ = Eigen::Matrix<double, MaxVars, 1>::Zero();  // 1 / L_kk
  Matrix J0_ = Matrix::Zero();
  int n_ = 0;
  bool valid_ = false;
};

}  // namespace mcbf
