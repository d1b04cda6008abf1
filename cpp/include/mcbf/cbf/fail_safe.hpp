#pragma once
// The fail-safe command: what the controller sends when it cannot trust its own answer (a non-finite
// state, a failed safety QP, a stale state stream in the LCM daemon).
//
//   brake to a stop, smoothly and without reversing, steering held:
//     target acceleration a* = −a_max · clamp(v / v_brake, −1, 1)  (full braking above v_brake,
//                              proportional below, so v decays to 0 and never changes sign)
//     MSTTR: J = clamp((a* − a) / τ, ±J_max), ω1 = ω2 = 0 (both steering angles held)
//     SSTTR: a = a*, δ1 = the last applied δ1 (held), within its bounds
//   With no trustworthy state at all (never received one), the last applied input's steering is
//   held and the longitudinal input is zero for the MSTTR (J = 0 holds the current deceleration
//   of a vehicle already braking) and −a_max for the SSTTR.
// It is computed from the last finite state the caller has, never from a non-finite one.

#include <algorithm>
#include <cmath>

#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace mcbf {

/// Speed below which the fail-safe brakes proportionally [m/s].
constexpr double kFailSafeBrakeSpeed = 1.0;
/// Time constant of the MSTTR's acceleration loop in the fail-safe [s].
constexpr double kFailSafeAccelTimeConstant = 0.3;

inline double fail_safe_target_accel(double v, double a_max) {
  return -a_max * std::clamp(v / kFailSafeBrakeSpeed, -1.0, 1.0);
}

/// Fail-safe input of the MSTTR at the last finite state x (nullptr: none known).
inline Msttr::Input fail_safe_input(const Msttr& model, const Msttr::State* x, const Msttr::Input& /*u_last*/) {
  const MsttrLimits& l = model.params().limits;
  Msttr::Input u = Msttr::Input::Zero();
  if (x != nullptr && x->allFinite()) {
    const double target = fail_safe_target_accel((*x)[Msttr::kV], l.a_max);
    u[Msttr::kJerk] = std::clamp((target - (*x)[Msttr::kA]) / kFailSafeAccelTimeConstant, -l.jerk_max, l.jerk_max);
  }
  return u;
}

/// Fail-safe input of the SSTTR at the last finite state x (nullptr: none known).
inline Ssttr::Input fail_safe_input(const Ssttr& model, const Ssttr::State* x, const Ssttr::Input& u_last) {
  const SsttrLimits& l = model.params().limits;
  Ssttr::Input u;
  const double delta = std::isfinite(u_last[Ssttr::kDelta1]) ? u_last[Ssttr::kDelta1] : 0.0;
  u[Ssttr::kDelta1] = std::clamp(delta, -l.delta1_max, l.delta1_max);
  u[Ssttr::kAccel] = (x != nullptr && x->allFinite()) ? fail_safe_target_accel((*x)[Ssttr::kV], l.a_max) : -l.a_max;
  return u;
}

}  // namespace mcbf
