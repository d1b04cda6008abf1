#pragma once
// The jerk-limited stop: the fastest stop of a vehicle whose jerk J is held over each period T, within
// |J| <= J_max and |a| <= a_max, that never reverses and ends exactly at rest (v = a = 0 at a period's
// end). It is what the MSTTR's fail-safe and backup manoeuvres brake by.
//
// A proportional law a* = −a_max clamp(v / v_brake) tracked through the jerk creeps at centimetres per
// second for seconds and overshoots into reverse (its loop's poles are complex); a crossing obstacle
// reaches a vehicle that creeps. This law is the discrete-time form of the time-optimal (bang-bang)
// stop, as Ruckig computes it in continuous time: brake as hard as the bounds allow for as long as a
// landing remains possible from the state one period later, then land.
//
// The landing (v >= 0; the mirrored state for v < 0): jerk J1 over one period, then Jc over N − 1
// periods, ending at v = a = 0. With q = 2v + aT the two end conditions give, in closed form,
//     Jc = q / (T² N (N − 1)),   J1 = −a / T − q / (T² N),   a after the first period a1 = −q / (T N).
// It never reverses exactly when q >= 0: a1 <= 0, so v falls monotonically to 0 over the last N − 1
// periods; and in the first, v(t) is convex with its minimum at −a / J1 > T (J1 < −a / T), so v >= v1 =
// (v + aT/2)(1 − 1/N) >= 0. Its bounds are monotone in N: |Jc| <= J_max, |a1| <= a_max and J1 >= −J_max
// hold from some N up, J1 <= J_max up to some N (only when a < −J_max T). The shortest landing is
// therefore the smallest N above the lower bounds, in closed form, and exists when it is below the upper.
//
// Bounded work: a handful of floating-point operations per call; no loop but stop_distance()'s, which
// runs at most max_periods periods.

#include <algorithm>
#include <cmath>

namespace mcbf {

/// The bounds a stop keeps and the period its jerk is held.
struct StopLimits {
  double period = 0.2;     ///< [s] the jerk is held for one period
  double jerk_max = 2.5;   ///< [m/s³] |J|
  double accel_max = 1.0;  ///< [m/s²] |a|
};

/// A landing from (v, a): jerk `first` for one period, then `rest` for periods − 1, ending at rest.
struct StopLanding {
  int periods = 0;  ///< 0: no landing without reversing within the bounds
  double first = 0.0;
  double rest = 0.0;
  bool exists() const { return periods > 0; }
};

/// The longest landing searched [periods]: 2,000 periods (400 s at 0.2 s) is beyond any stop within
/// the models' bounds (20 m/s at 1 m/s², 20 s).
constexpr int kStopMaxPeriods = 2000;

namespace stop_detail {
/// Relative slack on the bounds: the closed form is exact up to rounding.
constexpr double kSlack = 1e-9;

inline StopLanding landing(double v, double a, const StopLimits& l, int n) {
  const double t = l.period, q = 2.0 * v + a * t;
  StopLanding out;
  out.periods = n;
  out.rest = q / (t * t * n * (n - 1.0));
  out.first = -a / t - q / (t * t * n);
  return out;
}

inline bool within(const StopLanding& s, double v, double a, const StopLimits& l) {
  const double j = l.jerk_max * (1.0 + kSlack), am = l.accel_max * (1.0 + kSlack);
  const double q = 2.0 * v + a * l.period;
  return std::abs(s.rest) <= j && std::abs(s.first) <= j && q / (l.period * s.periods) <= am;
}
}  // namespace stop_detail

/// The shortest landing from (v >= 0, a), or none (periods = 0) within max_periods.
inline StopLanding shortest_landing(double v, double a, const StopLimits& l, int max_periods = kStopMaxPeriods) {
  const double t = l.period;
  double q = 2.0 * v + a * t;
  // The last period of a landing has q = 0 exactly, which rounding leaves a few ulps either side.
  if (q < 0.0 && q >= -stop_detail::kSlack * (2.0 * std::abs(v) + std::abs(a) * t) - 1e-12) q = 0.0;
  if (!(v >= 0.0) || !(q >= 0.0) || !(std::abs(a) <= l.accel_max * (1.0 + stop_detail::kSlack))) return {};
  if (q == 0.0) {  // v = −aT/2: releasing the braking within one period lands exactly
    if (std::abs(a / t) > l.jerk_max * (1.0 + stop_detail::kSlack)) return {};
    return StopLanding{2, -a / t, 0.0};
  }
  // The lower bounds on N: |Jc| <= J_max, |a1| <= a_max, J1 >= −J_max.
  const double c = q / (t * t * l.jerk_max);
  double lower = std::max({2.0, 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * c)), q / (t * l.accel_max)});
  const double release = l.jerk_max - a / t;  // J1 >= −J_max needs q / (T² N) <= J_max − a / T
  if (release <= 0.0) return {};
  lower = std::max(lower, q / (t * t * release));
  // The upper bound: J1 <= J_max needs q / (T² N) >= −a / T − J_max (binding when a < −J_max T).
  const double excess = -a / t - l.jerk_max;
  const double upper = excess > 0.0 ? q / (t * t * excess) : static_cast<double>(max_periods);
  int n = static_cast<int>(std::ceil(lower - 1e-9));
  for (int tries = 0; tries < 3 && n <= max_periods && n <= upper * (1.0 + 1e-9) + 1e-9; ++tries, ++n) {
    const StopLanding s = stop_detail::landing(v, a, l, n);
    if (stop_detail::within(s, v, a, l)) return s;
  }
  return {};
}

/// Whether some stop from (v, a) within the bounds never reverses: from v >= 0 with a >= 0 one always
/// does (brake); decelerating, when a landing is left (braking harder would only come to rest sooner with
/// more deceleration left). Mirrored for v < 0.
inline bool stops_without_reversing(double v, double a, const StopLimits& l, int max_periods = kStopMaxPeriods) {
  if (v == 0.0 && a == 0.0) return true;
  const double sign = (v < 0.0 || (v == 0.0 && a < 0.0)) ? -1.0 : 1.0;
  v *= sign;
  a *= sign;
  if (a >= 0.0) return std::abs(a) <= l.accel_max * (1.0 + stop_detail::kSlack);
  return shortest_landing(v, a, l, max_periods).exists();
}

/// The jerk of the stop for this period, at (v, a): brake as hard as the bounds allow while a landing
/// remains from the state a period later, else the shortest landing's first jerk. From a state with no
/// landing at all (v + aT/2 of the other sign than v: a reversal is already unavoidable, or |a| > a_max)
/// it releases the acceleration as fast as it can, the best there is.
inline double stop_jerk(double v, double a, const StopLimits& l, int max_periods = kStopMaxPeriods) {
  if (v == 0.0 && a == 0.0) return 0.0;
  const double sign = (v < 0.0 || (v == 0.0 && a < 0.0)) ? -1.0 : 1.0;
  v *= sign;
  a *= sign;
  const double t = l.period;
  const double hard = std::clamp((-l.accel_max - a) / t, -l.jerk_max, l.jerk_max);
  const double v1 = v + a * t + 0.5 * hard * t * t, a1 = a + hard * t;
  // hard <= 0 keeps v concave over the period, so v >= 0 at both ends is v >= 0 throughout.
  if (hard <= 0.0 && v1 >= 0.0 && shortest_landing(v1, a1, l, max_periods).exists()) return sign * hard;
  const StopLanding s = shortest_landing(v, a, l, max_periods);
  if (s.exists()) return sign * s.first;
  return sign * std::clamp(-a / t, -l.jerk_max, l.jerk_max);
}

/// The distance the stop still travels from (v, a) (signed, along v), period by period; at most
/// max_periods periods (what is left after them is not counted: a caller checks |v| first).
inline double stop_distance(double v, double a, const StopLimits& l, int max_periods = kStopMaxPeriods) {
  const double t = l.period;
  double d = 0.0;
  for (int k = 0; k < max_periods && (v != 0.0 || a != 0.0); ++k) {
    const double j = stop_jerk(v, a, l, max_periods);
    d += v * t + 0.5 * a * t * t + j * t * t * t / 6.0;
    const double v_next = v + a * t + 0.5 * j * t * t, a_next = a + j * t;
    // The landing ends at rest up to rounding: snap it there, so that the loop ends.
    const bool landed =
        std::abs(v_next) <= 1e-12 * (1.0 + std::abs(v)) && std::abs(a_next) <= 1e-12 * (1.0 + std::abs(a));
    v = landed ? 0.0 : v_next;
    a = landed ? 0.0 : a_next;
  }
  return d;
}

}  // namespace mcbf
