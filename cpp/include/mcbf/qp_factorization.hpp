#pragma once
// The Cholesky factorisation of a QP's Hessian, kept apart from the solver so that a caller
// whose H is constant between solves (the safety filter's H is a constant diagonal, the MPC's
// condensed Hessian is constant for a fixed weighting) factorises it once and reuses it:
// QpSolver::solve(problem, factorization).

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace mcbf {

/// H = L Lᵀ of the symmetric part ½(H + Hᵀ) of the top-left n×n block of an H, plus
/// J0 = L⁻ᵀ (upper triangular), the starting basis of the Goldfarb–Idnani method.
/// compute() is allocation-free.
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
    double max_diag = 0.0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(H(i, j))) return false;
    for (int i = 0; i < n; ++i) max_diag = std::fmax(max_diag, std::fabs(H(i, i)));
    const double pivot_floor = n * std::numeric_limits<double>::epsilon() * max_diag;
    if (!(max_diag > 0.0)) return false;
    // Cholesky–Banachiewicz on the symmetric part; a skew part does not change zᵀHz.
    for (int j = 0; j < n; ++j) {
      double diag = H(j, j);
      for (int k = 0; k < j; ++k) diag -= L_(j, k) * L_(j, k);
      if (!(diag > pivot_floor)) return false;
      const double ljj = std::sqrt(diag);
      L_(j, j) = ljj;
      for (int i = j + 1; i < n; ++i) {
        double s = 0.5 * (H(i, j) + H(j, i));
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s / ljj;
      }
      for (int i = 0; i < j; ++i) L_(i, j) = 0.0;
    }
    // J0 = L⁻ᵀ: column j of L⁻¹ by forward substitution, stored as row j of J0.
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < j; ++i) J0_(j, i) = 0.0;
      J0_(j, j) = 1.0 / L_(j, j);
      for (int i = j + 1; i < n; ++i) {
        double s = 0.0;
        for (int k = j; k < i; ++k) s -= L_(i, k) * J0_(j, k);
        J0_(j, i) = s / L_(i, i);
      }
    }
    n_ = n;
    valid_ = true;
    return true;
  }

  bool valid() const { return valid_; }
  /// The factorised size n (0 when not valid).
  int size() const { return n_; }
  /// Lower-triangular L with H = L Lᵀ (top-left n×n block meaningful).
  const Matrix& L() const { return L_; }
  /// Upper-triangular L⁻ᵀ (top-left n×n block meaningful).
  const Matrix& J0() const { return J0_; }

 private:
  Matrix L_ = Matrix::Zero();
  Matrix J0_ = Matrix::Zero();
  int n_ = 0;
  bool valid_ = false;
};

}  // namespace mcbf
