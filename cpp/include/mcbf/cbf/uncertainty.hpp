#pragma once
// Declared uncertainty and the clearance margins that cover it (docs/uncertainty.md derives them).
//
// The filter keeps a point p of a body at ρ + r from every obstacle disc, computed on the controller's
// model at the measured state and the reported obstacle. When the truth may differ — the wheelbases lie
// in intervals, the state estimate and the obstacle list are within declared bounds of the truth, and a
// command takes effect up to `delay` after the measurement it answers — each point barrier's clearance is
// raised by a margin that bounds how far the true point can be from the modelled one, and how much
// closer the true point and obstacle can come before the command acts:
//
//   clearance ρ' = ρ + static_margin(point) + obstacle errors + delay · (point speed + obstacle speed).
//
// static_margin is exact (a worst case over the intervals, not a linearisation): the test samples the
// parameter intervals and state errors and checks no sample moves the point farther. The delay term
// bounds the distance the point and the obstacle can each travel within the delay at the speed bound
// of this step. Zero uncertainty gives ρ' = ρ: the filter of the nominal model, bit for bit.

#include <algorithm>
#include <cmath>
#include <limits>

#include "mcbf/model/body.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/model/ssttr.hpp"

namespace mcbf {

/// What the controller is told of the truth's distance from its model and inputs. All zero: exact.
struct DeclaredUncertainty {
  double l1_low = 0.0, l1_high = 0.0;  ///< the true l1 lies in [low, high] [m]; both 0: the model's
  double l2_low = 0.0, l2_high = 0.0;  ///< the same for l2
  double position = 0.0;               ///< |(x1, y1) estimate − truth|, Euclidean [m]
  double heading = 0.0;                ///< |θ estimate − truth| [rad]
  double articulation = 0.0;           ///< |ψ estimate − truth| [rad]
  double speed = 0.0;                  ///< |v estimate − truth| [m/s]
  double obstacle_position = 0.0;      ///< |obstacle centre reported − true|, Euclidean [m]
  double obstacle_radius = 0.0;        ///< |radius reported − true| [m]
  double delay = 0.0;                  ///< a command takes effect this long after it is issued [s]
  double measurement_delay = 0.0;      ///< a measurement is this old when it arrives [s]
  /// Each body's box may reach this much farther on every side than the model's footprint [m]: the
  /// barrier points must cover the grown box (it moves no point, so it adds no margin).
  double footprint = 0.0;

  /// From the instant a measurement describes to the instant its command acts [s].
  double total_delay() const { return delay + measurement_delay; }
  bool any() const {
    return l1_low > 0 || l1_high > 0 || l2_low > 0 || l2_high > 0 || position > 0 || heading > 0 || articulation > 0 ||
           speed > 0 || obstacle_position > 0 || obstacle_radius > 0 || delay > 0 || measurement_delay > 0;
  }
};

namespace uncertainty_detail {
/// [low, high] of a wheelbase: the declared interval, or the model's value alone.
inline void interval(double nominal, double low, double high, double& lo, double& hi) {
  if (low == 0.0 && high == 0.0) {
    lo = hi = nominal;
  } else {
    lo = std::min(low, nominal);
    hi = std::max(high, nominal);
  }
}
}  // namespace uncertainty_detail

/// Bound on |p_true − p_model| for the point `offset` ahead of `body`'s reference point, over every
/// state error and wheelbase within the declared bounds [m]:
///   tractor: p = p1 + d e(θ): e_p + |d| e_θ.
///   trailer: p = p1 − (l2 − d) e(φ), φ = θ − ψ: the difference beyond p1's is
///     (l2' − l2) e(φ') + (l2 − d)(e(φ') − e(φ)) = a + b, with |a| <= Δl, |b| <= B = |l2 − d| Δφ
///     (a chord is shorter than its arc, Δφ <= e_θ + e_ψ), and b perpendicular to e((φ + φ')/2),
///     so at most Δφ/2 off perpendicular to a: |a + b|² <= Δl² + B² + 2 Δl B sin(Δφ/2).
inline double static_point_margin(double l2, Body body, double offset, const DeclaredUncertainty& u) {
  if (body == Body::kTractor) return u.position + std::abs(offset) * u.heading;
  double lo, hi;
  uncertainty_detail::interval(l2, u.l2_low, u.l2_high, lo, hi);
  const double shift = std::max(std::abs(lo - l2), std::abs(hi - l2));
  const double turn = std::min(u.heading + u.articulation, M_PI);
  const double swing = std::abs(l2 - offset) * turn;
  return u.position + std::sqrt(shift * shift + swing * swing + 2.0 * shift * swing * std::sin(0.5 * turn));
}

/// |v_trailer-axle-lateral| / |v|: the trailer's yaw rate times l2 per unit speed, bounded over the
/// model's steering limits: MSTTR |tanδ2 cosψ + sinψ| ≤ 1/cos δ2max; SSTTR |sinψ| ≤ 1.
inline double trailer_turn_factor(const Msttr& m) { return 1.0 / std::cos(m.params().limits.delta2_max); }
inline double trailer_turn_factor(const Ssttr&) { return 1.0; }

/// Bound on the speed of the point, per unit of the tractor's speed |v| (the point moves at most this
/// times |v|): tractor p1 + d e(θ): 1 + |d| tanδ1max / l1; trailer p1 − (l2 − d) e(θ2) with
/// l2 θ̇2 = v·(turn factor): 1 + |l2 − d| / l2 · factor, worst over the declared intervals.
template <class Model>
double point_speed_factor(const Model& model, Body body, double offset, const DeclaredUncertainty& u) {
  const auto& p = model.params();
  if (body == Body::kTractor) {
    double lo, hi;
    uncertainty_detail::interval(p.l1, u.l1_low, u.l1_high, lo, hi);
    return 1.0 + std::abs(offset) * std::tan(p.limits.delta1_max) / lo;
  }
  double lo, hi;
  uncertainty_detail::interval(p.l2, u.l2_low, u.l2_high, lo, hi);
  // |l2' − d| / l2' = |1 − d s| with s = 1/l2' is convex in s: its largest value is at an end.
  const double lever = std::max(std::abs(lo - offset) / lo, std::abs(hi - offset) / hi);
  return 1.0 + lever * trailer_turn_factor(model);
}

/// The speed bound over the delay from the measured speed: |v| + e_v + a_max·total delay (the filter holds
/// |a| <= a_max), at most v_max.
template <class Model>
double delay_speed_bound(const Model& model, double measured_speed, const DeclaredUncertainty& u) {
  const auto& l = model.params().limits;
  return std::min(l.v_max, std::abs(measured_speed) + u.speed + l.a_max * u.total_delay());
}

/// How far the truth can drift from a committed plan's state per input switch that took effect up to
/// `delay` earlier than the plan assumed. A command acts anywhere within the declared delay of its
/// issue; the step predicts and verifies as if at its end, so the truth may switch to each new input
/// up to `delay` early, and every state's rate differs over that while. First order over the `period`
/// after the switch, at speeds up to `speed`, the worst switch within the input bounds:
///   MSTTR (J, ω1, ω2 integrate into a, δ1, δ2): Δa = 2 J_max d, Δδ_i = 2 ω_i,max d; then, over
///     h = T + d, Δv = Δa h, Δθ = (v Δδ1 / (l1 cos²δ1max) + Δv tanδ1max / l1) h, the trailer's heading
///     (v Δδ2 / (l2 cos²δ2max) + Δv (turn factor) / l2) h more for ψ, the position (Δv + v Δθ) h;
///   SSTTR (a, δ1 act at once): Δv = 2 a_max d, Δθ = (v ω1max T / (l1 cos²δ1max)) d + Δv tanδ1max / l1 h,
///     ψ as θ plus Δv / l2 h, the position as above.
struct DelayDrift {
  double speed = 0.0, accel = 0.0, steer1 = 0.0, steer2 = 0.0, heading = 0.0, articulation = 0.0, position = 0.0;
};

inline DelayDrift delay_drift(const Msttr& m, double delay, double period, double speed) {
  const auto& p = m.params();
  const auto& l = p.limits;
  const double h = period + delay, c1 = std::cos(l.delta1_max), c2 = std::cos(l.delta2_max);
  DelayDrift d;
  d.accel = 2.0 * l.jerk_max * delay;
  d.steer1 = 2.0 * l.omega1_max * delay;
  d.steer2 = 2.0 * l.omega2_max * delay;
  d.speed = d.accel * h;
  d.heading = (speed * d.steer1 / (p.l1 * c1 * c1) + d.speed * std::tan(l.delta1_max) / p.l1) * h;
  d.articulation = d.heading + (speed * d.steer2 / (p.l2 * c2 * c2) + d.speed * trailer_turn_factor(m) / p.l2) * h;
  d.position = (d.speed + speed * d.heading) * h;
  return d;
}

inline DelayDrift delay_drift(const Ssttr& m, double delay, double period, double speed) {
  const auto& p = m.params();
  const auto& l = p.limits;
  const double h = period + delay, c1 = std::cos(l.delta1_max);
  DelayDrift d;
  d.speed = 2.0 * l.a_max * delay;
  d.heading = speed * l.omega1_max * period / (p.l1 * c1 * c1) * delay + d.speed * std::tan(l.delta1_max) / p.l1 * h;
  d.articulation = d.heading + d.speed / p.l2 * h;
  d.position = (d.speed + speed * d.heading) * h;
  return d;
}

/// The declared bounds on obstacle o's reported position and radius errors [m]: its own where it
/// declares them (Obstacle::position_error, radius_error >= 0), else the controller's default.
inline double obstacle_position_error(const Obstacle& o, const DeclaredUncertainty& u) {
  return o.position_error >= 0.0 ? o.position_error : u.obstacle_position;
}
inline double obstacle_radius_error(const Obstacle& o, const DeclaredUncertainty& u) {
  return o.radius_error >= 0.0 ? o.radius_error : u.obstacle_radius;
}
/// Whether o declares an error of its own above zero (its clearances then carry a margin, whatever
/// else is declared).
inline bool declares_error(const Obstacle& o) { return o.position_error > 0.0 || o.radius_error > 0.0; }

/// The clearance that covers the declared uncertainty at one barrier point: its ρ raised by the
/// point's static margin (static_point_margin), the obstacle's position and radius errors
/// (`obstacle_error`, their sum), and what the point (at most `point_speed`) and the obstacle
/// (`obstacle_speed`) travel over the declared delays. The safety filter's barriers and the detour
/// planner's checks both use it.
inline double inflated_clearance(double clearance, double static_margin, const DeclaredUncertainty& u,
                                 double point_speed, double obstacle_speed, double obstacle_error) {
  return clearance + static_margin + obstacle_error + u.total_delay() * (point_speed + obstacle_speed);
}

}  // namespace mcbf
