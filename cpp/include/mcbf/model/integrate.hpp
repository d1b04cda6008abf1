#pragma once
// Fixed-step classical Runge-Kutta (RK4) with the input held constant (zero-order hold) over a
// control period — how a sampled controller drives the vehicle between two control instants.
//
// Works with any model that provides `State`, `Input` and `dynamics<double>(x, u)` (Msttr, Ssttr).
// Nothing here allocates; the work is bounded by `max_substeps`; a bad argument or a blow-up is a
// status, never an exception or a silently wrong state.

#include <Eigen/Dense>
#include <cmath>

namespace mcbf {

/// Outcome of a checked integration. Anything but kOk leaves the output untouched.
enum class IntegrateStatus : int {
  kOk = 0,
  kNonFiniteState,   ///< the initial state has a NaN or an infinity
  kNonFiniteInput,   ///< the held input has a NaN or an infinity
  kInvalidDuration,  ///< duration (or dt) is negative or not finite
  kInvalidSubstep,   ///< substep is not finite and > 0
  kTooManySubsteps,  ///< duration / substep would need more than max_substeps steps
  kNonFiniteResult,  ///< the solution left the finite numbers (e.g. tan δ at δ = π/2)
};

/// A short lower-case name of the status, for logs and error messages.
inline const char* to_string(IntegrateStatus s) {
  switch (s) {
    case IntegrateStatus::kOk: return "ok";
    case IntegrateStatus::kNonFiniteState: return "non-finite state";
    case IntegrateStatus::kNonFiniteInput: return "non-finite input";
    case IntegrateStatus::kInvalidDuration: return "invalid duration (expected a finite number >= 0)";
    case IntegrateStatus::kInvalidSubstep: return "invalid substep (expected a finite number > 0)";
    case IntegrateStatus::kTooManySubsteps: return "too many substeps (duration / substep > max_substeps)";
    case IntegrateStatus::kNonFiniteResult: return "non-finite result";
  }
  return "unknown";
}

/// Default bound on the number of RK4 substeps of one integrate() call.
constexpr int kDefaultMaxSubsteps = 100000;

/// One RK4 step of length dt with u held. The unchecked kernel: the caller guarantees finite
/// x, u, dt (inner loops that already validated them use this one).
template <class Model>
typename Model::State rk4_step(const Model& model, const typename Model::State& x, const typename Model::Input& u,
                               double dt) {
  using State = typename Model::State;
  const State k1 = model.template dynamics<double>(x, u);
  const State x2 = x + (0.5 * dt) * k1;
  const State k2 = model.template dynamics<double>(x2, u);
  const State x3 = x + (0.5 * dt) * k2;
  const State k3 = model.template dynamics<double>(x3, u);
  const State x4 = x + dt * k3;
  const State k4 = model.template dynamics<double>(x4, u);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// rk4_step with the steering's factors taken once (s = model.steering(x, u), where
/// Model::holds_steering(u)): the same result, bit for bit, without a tangent per stage.
template <class Model>
typename Model::State rk4_step_held_steering(const Model& model, const typename Model::State& x,
                                             const typename Model::Input& u, double dt,
                                             const typename Model::Steering& s) {
  using State = typename Model::State;
  const State k1 = model.dynamics(x, u, s);
  const State x2 = x + (0.5 * dt) * k1;
  const State k2 = model.dynamics(x2, u, s);
  const State x3 = x + (0.5 * dt) * k2;
  const State k3 = model.dynamics(x3, u, s);
  const State x4 = x + dt * k3;
  const State k4 = model.dynamics(x4, u, s);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// Checked RK4 step: validates x, u and dt (finite, dt >= 0) and the result. On kOk writes
/// x_next (which may alias x); otherwise leaves it untouched.
template <class Model>
IntegrateStatus rk4_step(const Model& model, const typename Model::State& x, const typename Model::Input& u, double dt,
                         typename Model::State& x_next) {
  if (!x.allFinite()) return IntegrateStatus::kNonFiniteState;
  if (!u.allFinite()) return IntegrateStatus::kNonFiniteInput;
  if (!(std::isfinite(dt) && dt >= 0.0)) return IntegrateStatus::kInvalidDuration;
  const typename Model::State y = rk4_step(model, x, u, dt);
  if (!y.allFinite()) return IntegrateStatus::kNonFiniteResult;
  x_next = y;
  return IntegrateStatus::kOk;
}

/// The number of RK4 substeps integrate() takes for `duration` with `substep` (0 for a zero
/// duration, -1 when more than max_substeps would be needed). A duration within 1e-9 relative of
/// a whole number of substeps takes that number (no sliver step from rounding, e.g. 0.3 / 0.1).
inline int substep_count(double duration, double substep, int max_substeps = kDefaultMaxSubsteps) {
  if (duration <= 0.0) return 0;
  const double q = duration / substep;
  if (!(q <= static_cast<double>(max_substeps) * (1.0 + 1e-9))) return -1;
  const double k = std::round(q);
  const double n = (k >= 1.0 && std::abs(q - k) <= 1e-9 * k) ? k : std::ceil(q);
  if (n > max_substeps) return -1;
  return n < 1.0 ? 1 : static_cast<int>(n);
}

/// Integrates ẋ = F(x, u) with u held over `duration` seconds in RK4 steps of `substep`; the last
/// step is shortened so that the steps add up to `duration` exactly. On kOk writes x_end (which
/// may alias x); otherwise leaves it untouched. `substeps_taken`, when given, receives the count.
template <class Model>
IntegrateStatus integrate(const Model& model, const typename Model::State& x, const typename Model::Input& u,
                          double duration, double substep, typename Model::State& x_end,
                          int max_substeps = kDefaultMaxSubsteps, int* substeps_taken = nullptr) {
  if (!x.allFinite()) return IntegrateStatus::kNonFiniteState;
  if (!u.allFinite()) return IntegrateStatus::kNonFiniteInput;
  if (!(std::isfinite(duration) && duration >= 0.0)) return IntegrateStatus::kInvalidDuration;
  if (!(std::isfinite(substep) && substep > 0.0)) return IntegrateStatus::kInvalidSubstep;
  const int n = substep_count(duration, substep, max_substeps);
  if (n < 0) return IntegrateStatus::kTooManySubsteps;
  typename Model::State y = x;
  for (int i = 0; i < n; ++i) {
    // The last step covers what is left, so rounding never adds or loses time.
    const double h = (i + 1 < n) ? substep : duration - substep * (n - 1);
    y = rk4_step(model, y, u, h);
    // Checked every step: stop at the first blow-up instead of iterating on NaN.
    if (!y.allFinite()) return IntegrateStatus::kNonFiniteResult;
  }
  x_end = y;
  if (substeps_taken) *substeps_taken = n;
  return IntegrateStatus::kOk;
}

}  // namespace mcbf
