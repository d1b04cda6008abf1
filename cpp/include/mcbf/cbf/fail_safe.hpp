#pragma once
// The fail-safe command: what the controller sends when it cannot trust its own answer (a non-finite
// state, a failed safety QP, a stale state stream in the LCM daemon), and what every backup manoeuvre
// brakes by (backup.hpp).
//
//   the fastest stop within the bounds that never reverses and ends at rest, steering held, for an
//   input held over each period T:
//     MSTTR: the jerk-limited stop (stop_law.hpp: full braking while a landing remains, then the
//            landing, v = a = 0 at a period's end), ω1 = ω2 = 0 (both steering angles held)
//     SSTTR: a = −a_max clamp(v / (a_max T), −1, 1) (full braking, then a = −v / T, which stops it
//            exactly at the period's end), δ1 = the last applied δ1 (held), within its bounds
//   With no trustworthy state at all (never received one), the last applied input's steering is
//   held and the longitudinal input is zero for the MSTTR (J = 0 holds the current deceleration
//   of a vehicle already braking) and −a_max for the SSTTR.
// It is computed from the last finite state the caller has, never from a non-finite one.

#include <algorithm>
#include <cmath>

#include "mcbf/cbf/stop_law.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace mcbf {

/// The MSTTR's stop bounds for jerk held over `period`.
inline StopLimits stop_limits(const Msttr& model, double period) {
  const MsttrLimits& l = model.params().limits;
  return StopLimits{period, l.jerk_max, l.a_max};
}

/// The MSTTR's braking on a speed estimate with a declared error: a* = −a_max clamp(v / v_brake),
/// tracked through the jerk with lag τ. The jerk-limited stop is bang-bang near rest, and on an estimate
/// that jitters by tenths of a m/s about zero it chatters between ±J_max (measured on turn90 with the
/// declared state noise: the vehicle rocked at rest, its true v down to −0.35 m/s, 245 relaxed steps,
/// blocked). This low-gain law averages the noise instead.
constexpr double kNoisyBrakeSpeed = 1.0;         ///< v_brake [m/s]
constexpr double kNoisyAccelTimeConstant = 0.3;  ///< τ [s]

inline double proportional_stop_jerk(double v, double a, const MsttrLimits& l) {
  const double target = -l.a_max * std::clamp(v / kNoisyBrakeSpeed, -1.0, 1.0);
  return std::clamp((target - a) / kNoisyAccelTimeConstant, -l.jerk_max, l.jerk_max);
}

/// Fail-safe input of the MSTTR at the last finite state x (nullptr: none known), held for `period`;
/// `speed_error` the declared bound on the speed estimate's error (0: the jerk-limited stop).
inline Msttr::Input fail_safe_input(const Msttr& model, const Msttr::State* x, const Msttr::Input& /*u_last*/,
                                    double period, double speed_error = 0.0) {
  Msttr::Input u = Msttr::Input::Zero();
  if (x != nullptr && x->allFinite()) {
    const double v = (*x)[Msttr::kV], a = (*x)[Msttr::kA];
    u[Msttr::kJerk] = speed_error > 0.0 ? proportional_stop_jerk(v, a, model.params().limits)
                                        : stop_jerk(v, a, stop_limits(model, period));
  }
  return u;
}

/// The SSTTR's braking for acceleration held over `period`: full braking down to a_max T, then the
/// deceleration that stops it exactly at the period's end.
inline double ssttr_stop_accel(double v, double a_max, double period) {
  return -a_max * std::clamp(v / (a_max * period), -1.0, 1.0);
}

/// Fail-safe input of the SSTTR at the last finite state x (nullptr: none known), held for `period`.
inline Ssttr::Input fail_safe_input(const Ssttr& model, const Ssttr::State* x, const Ssttr::Input& u_last,
                                    double period, double speed_error = 0.0) {
  const SsttrLimits& l = model.params().limits;
  Ssttr::Input u;
  const double delta = std::isfinite(u_last[Ssttr::kDelta1]) ? u_last[Ssttr::kDelta1] : 0.0;
  u[Ssttr::kDelta1] = std::clamp(delta, -l.delta1_max, l.delta1_max);
  // On a speed estimate with a declared error the deadbeat braking's gain 1 / T would turn its jitter
  // into full braking and back: the low-gain law then, as for the MSTTR.
  const double v_brake = speed_error > 0.0 ? kNoisyBrakeSpeed : l.a_max * period;
  u[Ssttr::kAccel] =
      (x != nullptr && x->allFinite()) ? -l.a_max * std::clamp((*x)[Ssttr::kV] / v_brake, -1.0, 1.0) : -l.a_max;
  return u;
}

/// The nominal input, kept from rolling back: no reference backs up, so a jerk that would carry v past
/// zero within the period, or leave no stop without reversing after it, is raised to the least one that
/// does not (bisection to 1e-6 of the jerk range: bounded work); the SSTTR's deceleration is limited to
/// v / T. A vehicle already rolling back is left as it is: the filter's check sees to it. With a declared
/// speed error (`speed_error` > 0) the nominal is left alone: the estimate cannot tell a reversal
/// within its error.
inline Msttr::Input without_reversal(const Msttr& model, const Msttr::State& x, Msttr::Input u, double period,
                                     double speed_error = 0.0) {
  const double v = x[Msttr::kV], a = x[Msttr::kA], t = period;
  if (speed_error > 0.0 || !(v >= 0.0) || !std::isfinite(u[Msttr::kJerk]) || !std::isfinite(a)) return u;
  const StopLimits l = stop_limits(model, period);
  const auto keeps_rolling_on = [&](double j) {
    const double v1 = v + a * t + 0.5 * j * t * t, a1 = a + j * t;
    double least = std::min(v, v1);
    if (j > 0.0 && a < 0.0 && -a / j < t) least = std::min(least, v - a * a / (2.0 * j));
    return least >= 0.0 && stops_without_reversing(v1, a1, l);
  };
  if (keeps_rolling_on(u[Msttr::kJerk]) || !keeps_rolling_on(l.jerk_max)) return u;
  double lo = u[Msttr::kJerk], hi = l.jerk_max;  // lo fails, hi holds
  for (int i = 0; i < 40 && hi - lo > 1e-6 * l.jerk_max; ++i) {
    const double mid = 0.5 * (lo + hi);
    (keeps_rolling_on(mid) ? hi : lo) = mid;
  }
  u[Msttr::kJerk] = hi;
  return u;
}

inline Ssttr::Input without_reversal(const Ssttr& model, const Ssttr::State& x, Ssttr::Input u, double period,
                                     double speed_error = 0.0) {
  const double v = x[Ssttr::kV];
  if (speed_error == 0.0 && v >= 0.0 && std::isfinite(u[Ssttr::kAccel]))
    u[Ssttr::kAccel] = std::max(u[Ssttr::kAccel], ssttr_stop_accel(v, model.params().limits.a_max, period));
  return u;
}

}  // namespace mcbf
