#pragma once
// Configuration of the multi-CBF safety filter, and the paper's configurations as factories.
//
// A configuration lists barrier *kinds*; the filter instantiates them per step:
//   - point barriers: a point fixed on a body (offset along its axis) kept a clearance ρ from every
//     obstacle disc, h = |p − o|² − (ρ + r)², one barrier per point and obstacle;
//   - state limits: |x_i| <= limit as two one-sided barriers.
// Relative degrees are found by the filter's own AD at construction (declared_degree = 0) or
// declared and then verified (a mismatch throws, naming the barrier). The points' discs must cover
// each protected body's box (model/covering.hpp), or the filter refuses the configuration.

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/barrier.hpp"
#include "mcbf/cbf/degree_gains.hpp"
#include "mcbf/cbf/gains.hpp"
#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/qp/problem.hpp"

namespace mcbf {

/// A point on a body to keep away from every obstacle: h = |p − o|² − (clearance + radius)².
struct PointBarrierSpec {
  Body body = Body::kTractor;
  double offset = 0.0;     ///< [m] ahead of the body's reference point along its axis
  double clearance = 1.0;  ///< ρ [m]: the safety distance is ρ + obstacle radius
  Gains gains = Gains::nested({1.0, 1.0});
  int declared_degree = 0;  ///< 0: found by AD; > 0: verified against the AD at construction
  /// γ [s²]: the barrier is h − γ v² (never above h). A point whose barrier the longitudinal input
  /// enters later than the steering (off the tractor's rear axle) gets braking authority from it.
  double speed_weight = 0.0;
};

/// |x_index| <= limit as the two barriers limit − x >= 0 ("upper") and x + limit >= 0 ("lower").
struct StateLimitSpec {
  int index = 0;
  double limit = std::numeric_limits<double>::quiet_NaN();  ///< NaN: the model's state_max()[index]
  Gains gains = Gains::nested({5.0});
  int declared_degree = 0;
};

/// Everything the filter needs besides the model. Validated by the SafetyFilter constructor.
struct SafetyFilterConfig {
  std::vector<PointBarrierSpec> points;
  std::vector<StateLimitSpec> state_limits;
  /// Diagonal weights W of the cost ½ (w − w_nom)ᵀ W (w − w_nom) in the affine input w; empty = ones.
  std::vector<double> weights;
  /// Quadratic penalty on the single slack of the relaxed problem (used only when the hard QP is
  /// infeasible). The barrier rows are normalised to unit norm, so the slack is a distance in w.
  double slack_penalty = 1e6;
  /// |L_g L_f^(r−1) h| below this (units of h^(r) per unit of w) is reported as lost authority.
  double authority_threshold = 1e-3;
  /// Relative tolerance of the per-step relative-degree check (input derivatives below order r).
  double degree_tolerance = 1e-9;
  QpSettings qp{};
  /// Declared uncertainty: every point barrier's clearance is raised to cover it (uncertainty.hpp).
  DeclaredUncertainty uncertainty{};
  /// The backup check (backup.hpp): when enabled, no input leaves the filter unless the period it is
  /// held and the brake-to-stop manoeuvre after it are verified safe; off, the paper's filter.
  BackupSettings backup{};
  /// The bodies the points protect (index: Body). The constructor refuses a configuration whose points
  /// leave any part of a protected body's box (the model's footprint grown by uncertainty.footprint)
  /// outside every disc of that body's points: a contact while every barrier holds would be silent.
  /// false says the filter keeps that body clear of nothing: the paper's ECBF baseline (the trailer),
  /// a filter of state limits only.
  std::array<bool, kNumBodies> protected_bodies{true, true};
};

/// A point barrier on `body` at `offset` with clearance ρ, with its body's gains for the point's own
/// relative degree (found by AD) and, where the longitudinal input does not enter its row, the speed
/// term γ = speed_weight (so that its row can brake). Throws std::invalid_argument naming `key` when
/// the gains have no list for that degree.
template <class Model>
PointBarrierSpec point_barrier(const Model& model, Body body, double offset, double clearance, const BodyGains& gains,
                               Gains::Form form, double speed_weight, const std::string& key) {
  const int r = point_relative_degree<3>(model, body, offset);
  const std::vector<double>* g = gains.of(body).of(r);
  if (!g)
    throw std::invalid_argument(key + ": no gains for relative degree " + std::to_string(r) + ", which the " +
                                body_name(body) + " point " + std::to_string(offset) +
                                " m ahead of its reference point has; give " + key + " = { " + std::to_string(r) +
                                " = [" + std::to_string(r) + " gains] }");
  const double gamma = point_barrier_can_brake<3>(model, body, offset, r) ? 0.0 : speed_weight;
  return {body, offset, clearance, form == Gains::Form::kNested ? Gains::nested(*g, key) : Gains::coefficients(*g, key),
          r,    gamma};
}

/// The MSTTR's state limits as barriers (the limits of Table 1 the paper leaves to the MPC):
///   |δ1|, |δ2| <= δmax (relative degree 1): k = 5 s⁻¹. Under a zero-order hold of period T the
///     sampled barrier δ⁺ = δ + Tω <= δ + kT(δmax − δ) cannot overshoot when kT <= 1, so k = 5 is
///     the largest gain that is exact at the paper's T = 0.2 s; it only bites within ω1max/k =
///     0.3 rad (ω2max/k = 0.1 rad) of the limit.
///   |ψ| <= ψmax (relative degree 2): nested [2, 5]: the inner level keeps k = 1/T as above, the
///     outer level allows ψ̇ <= 2(ψmax − ψ), a 0.5 s time constant, slower than the inner level
///     so the two do not fight.
///   |v| <= vmax (relative degree 2: v̇ = a, ȧ = J) as |ψ|, and |a| <= amax (relative degree 1) as
///     |δ1|: the limits of Table 1 the MPC's state bounds alone do not hold (they are dropped when
///     its QP is infeasible, and the filter's rectified input is not the MPC's).
inline std::vector<StateLimitSpec> default_state_limits(const Msttr& /*model*/) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {{Msttr::kDelta1, nan, Gains::nested({5.0}), 0},
          {Msttr::kDelta2, nan, Gains::nested({5.0}), 0},
          {Msttr::kPsi, nan, Gains::nested({2.0, 5.0}), 0},
          {Msttr::kV, nan, Gains::nested({2.0, 5.0}), 0},
          {Msttr::kA, nan, Gains::nested({5.0}), 0}};
}

/// The SSTTR's: |ψ| <= ψmax has relative degree 1 (tanδ1 enters ψ̇): k = 5 s⁻¹ for the sampled-data
/// reason given for the MSTTR's steering limits; so has |v| <= vmax (v̇ = a). δ1 and a are inputs
/// here, bounded by the QP's hard input bounds.
inline std::vector<StateLimitSpec> default_state_limits(const Ssttr& /*model*/) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {{Ssttr::kPsi, nan, Gains::nested({5.0}), 0}, {Ssttr::kV, nan, Gains::nested({5.0}), 0}};
}

inline BodyGains default_gains(const Msttr& /*model*/) { return msttr_default_gains(); }
inline BodyGains default_gains(const Ssttr& /*model*/) { return ssttr_default_gains(); }

/// The default multi-CBF configuration of a model: its own boxes covered (each body's fewest equal
/// discs on its axis within kDefaultCoveringTolerance of half its width, ρ = radius +
/// kDefaultCoveringMargin), each disc with its body's default gains for its relative degree and the
/// speed term where its row cannot brake, and the model's state limits. What a scenario without
/// [[safety.points]] or safety.covering gets.
template <class Model>
SafetyFilterConfig default_config(const Model& model) {
  SafetyFilterConfig c;
  const BodyGains gains = default_gains(model);
  for (int b = 0; b < kNumBodies; ++b) {
    const Body body = static_cast<Body>(b);
    const std::string key = std::string("safety_filter.default_config.") + body_name(body);
    for (const AxisDisc& d :
         covering_discs(model.footprint(body), 0, kDefaultCoveringTolerance, kDefaultCoveringMargin, key))
      c.points.push_back(
          point_barrier(model, body, d.offset, d.radius, gains, Gains::Form::kNested, kDefaultSpeedWeight, key));
  }
  c.state_limits = default_state_limits(model);
  return c;
}

/// The paper's multi-CBF configuration: the tractor's rear axle at ρ1 = 3.6 m (d1 = 4.6 m for r = 1 m)
/// with nested K1 = [1, 2, 2] (the SSTTR: its first two levels, [1, 2], so both vehicles keep the same
/// level sets m⁰, m¹), the trailer's rear axle at ρ2 = 2.0 m (d2 = 3 m) with nested K2 = [4, 4], no
/// speed term; plus the state limits the paper leaves to the MPC. Its discs cover only small boxes (a
/// 2 m wide tractor reaching at most 3.46 m from its axle, a trailer 1.73 m): the filter refuses it for
/// a model whose boxes stick out of them.
inline SafetyFilterConfig paper_config(const Msttr& model) {
  SafetyFilterConfig c;
  c.points.push_back({Body::kTractor, 0.0, 3.6, Gains::nested({1.0, 2.0, 2.0}), 0});
  c.points.push_back({Body::kTrailer, 0.0, 2.0, Gains::nested({4.0, 4.0}), 0});
  c.state_limits = default_state_limits(model);
  return c;
}
inline SafetyFilterConfig paper_config(const Ssttr& model) {
  SafetyFilterConfig c;
  c.points.push_back({Body::kTractor, 0.0, 3.6, Gains::nested({1.0, 2.0}), 0});
  c.points.push_back({Body::kTrailer, 0.0, 2.0, Gains::nested({4.0, 4.0}), 0});
  c.state_limits = default_state_limits(model);
  return c;
}

/// The paper's ECBF baseline for the SSTTR: one tractor barrier per obstacle (ρ1 = 3.6 m),
/// declared relative degree 2, coefficient gains K'1 = [1, 2]: h'' + 2h' + h >= 0, i.e.
/// (s + 1)², which is the nested chain [1, 1] (theorem-backed). No trailer barrier (the trailer is
/// not protected), no state limits: exactly the scheme the paper compares against. Refused for a
/// tractor box the 3.6 m disc does not cover.
inline SafetyFilterConfig ecbf_config(const Ssttr& /*model*/) {
  SafetyFilterConfig c;
  c.points.push_back({Body::kTractor, 0.0, 3.6, Gains::coefficients({1.0, 2.0}), 2});
  c.protected_bodies[static_cast<int>(Body::kTrailer)] = false;
  return c;
}

}  // namespace mcbf
