#pragma once
// Discrete linear time-varying (LTV) model about a reference (x_r, u_r), paper eq. (26_3):
//   x_{k+1} ≈ A_k x_k + B_k u_k + c_k,
//   A_k = I + ∂F/∂x T_s,  B_k = ∂F/∂u T_s,  c_k = (F − ∂F/∂x x_r − ∂F/∂u u_r) T_s,
// all evaluated at (x_r, u_r): the first-order Taylor expansion of F followed by a forward-Euler
// step of T_s. Built from the model's analytic jacobians(), never from the paper's appendix (which
// has typos, see docs/paper-notes.md). u is the model's physical input (for the SSTTR, [a, δ1]).
//
// Works with any model providing State, Input, StateMatrix, InputMatrix, dynamics<double>() and
// jacobians(). Fixed-size and allocation-free.

#include <Eigen/Dense>
#include <cmath>

namespace mcbf {

/// x_{k+1} = A x_k + B u_k + c, one sample period of a model linearised about a reference point.
template <class Model>
struct DiscreteLtv {
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  typename Model::State c;

  /// The predicted next state A x + B u + c.
  typename Model::State predict(const typename Model::State& x, const typename Model::Input& u) const {
    return A * x + B * u + c;
  }
};

/// Outcome of a checked linearisation. Anything but kOk leaves the output untouched.
enum class LinearizeStatus : int {
  kOk = 0,
  kNonFiniteState,     ///< x_r has a NaN or an infinity
  kNonFiniteInput,     ///< u_r has a NaN or an infinity
  kInvalidSampleTime,  ///< ts is not finite and > 0
  kNonFiniteResult,    ///< A, B or c is not finite (e.g. tan δ at δ = π/2)
};

/// A short lower-case name of the status, for logs and error messages.
inline const char* to_string(LinearizeStatus s) {
  switch (s) {
    case LinearizeStatus::kOk: return "ok";
    case LinearizeStatus::kNonFiniteState: return "non-finite reference state";
    case LinearizeStatus::kNonFiniteInput: return "non-finite reference input";
    case LinearizeStatus::kInvalidSampleTime: return "invalid sample time (expected a finite number > 0)";
    case LinearizeStatus::kNonFiniteResult: return "non-finite result";
  }
  return "unknown";
}

namespace detail {
template <class Model>
void linearize_into(const Model& model, const typename Model::State& x_r, const typename Model::Input& u_r, double ts,
                    DiscreteLtv<Model>& out) {
  typename Model::StateMatrix dfdx;
  typename Model::InputMatrix dfdu;
  model.jacobians(x_r, u_r, dfdx, dfdu);
  const typename Model::State f = model.template dynamics<double>(x_r, u_r);
  out.A = dfdx * ts;
  out.A.diagonal().array() += 1.0;
  out.B = dfdu * ts;
  out.c = (f - dfdx * x_r - dfdu * u_r) * ts;
}
}  // namespace detail

/// The unchecked kernel: the discrete LTV model about (x_r, u_r) with sample time ts. The caller
/// guarantees finite arguments and ts > 0 (e.g. an MPC that validated its reference once).
template <class Model>
DiscreteLtv<Model> linearize(const Model& model, const typename Model::State& x_r, const typename Model::Input& u_r,
                             double ts) {
  DiscreteLtv<Model> out;
  detail::linearize_into(model, x_r, u_r, ts, out);
  return out;
}

/// Checked linearisation: validates the arguments and the result; on kOk writes `out` (which is
/// otherwise left untouched).
template <class Model>
LinearizeStatus linearize(const Model& model, const typename Model::State& x_r, const typename Model::Input& u_r,
                          double ts, DiscreteLtv<Model>& out) {
  if (!x_r.allFinite()) return LinearizeStatus::kNonFiniteState;
  if (!u_r.allFinite()) return LinearizeStatus::kNonFiniteInput;
  if (!(std::isfinite(ts) && ts > 0.0)) return LinearizeStatus::kInvalidSampleTime;
  DiscreteLtv<Model> tmp;
  detail::linearize_into(model, x_r, u_r, ts, tmp);
  if (!(tmp.A.allFinite() && tmp.B.allFinite() && tmp.c.allFinite())) return LinearizeStatus::kNonFiniteResult;
  out = tmp;
  return LinearizeStatus::kOk;
}

}  // namespace mcbf
