#pragma once
// Configuration of the multi-CBF safety filter, and the paper's configurations as factories.
//
// A configuration lists barrier *kinds*; the filter instantiates them per step:
//   - point barriers: a point fixed on a body (offset along its axis) kept a clearance ρ from every
//     obstacle disc, h = |p − o|² − (ρ + r)², one barrier per point and obstacle;
//   - state limits: |x_i| <= limit as two one-sided barriers.
// Relative degrees are found by the filter's own AD at construction (declared_degree = 0) or
// declared and then verified (a mismatch throws, naming the barrier).

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/gains.hpp"
#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/model/body.hpp"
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
};

/// The paper's multi-CBF configuration for the MSTTR: tractor point (offset 0, ρ1 = 3.6 m, so
/// d1 = 4.6 m for r = 1 m) with nested K1 = [1, 2, 2], trailer point (ρ2 = 2.0 m, d2 = 3 m) with
/// nested K2 = [4, 4]; plus the state limits the paper leaves to the MPC, as barriers:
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
inline SafetyFilterConfig default_config(const Msttr& /*model*/) {
  SafetyFilterConfig c;
  c.points.push_back({Body::kTractor, 0.0, 3.6, Gains::nested({1.0, 2.0, 2.0}), 0});
  c.points.push_back({Body::kTrailer, 0.0, 2.0, Gains::nested({4.0, 4.0}), 0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.state_limits.push_back({Msttr::kDelta1, nan, Gains::nested({5.0}), 0});
  c.state_limits.push_back({Msttr::kDelta2, nan, Gains::nested({5.0}), 0});
  c.state_limits.push_back({Msttr::kPsi, nan, Gains::nested({2.0, 5.0}), 0});
  c.state_limits.push_back({Msttr::kV, nan, Gains::nested({2.0, 5.0}), 0});
  c.state_limits.push_back({Msttr::kA, nan, Gains::nested({5.0}), 0});
  return c;
}

/// Multi-CBF configuration for the SSTTR (affine input w = [a, tanδ1]). Both reference points
/// have relative degree 2 here. Tractor: nested [1, 2], i.e. the first two levels of the MSTTR
/// tractor chain [1, 2, 2], so both vehicles keep the same level sets m^0, m^1 and compare
/// fairly; trailer: [4, 4] as for the MSTTR. |ψ| <= ψmax has relative degree 1 (tanδ1 enters ψ̇):
/// k = 5 s⁻¹ for the sampled-data reason given for the MSTTR steering limits; so has |v| <= vmax
/// (v̇ = a). δ1 and a are inputs here, bounded by the QP's hard input bounds.
inline SafetyFilterConfig default_config(const Ssttr& /*model*/) {
  SafetyFilterConfig c;
  c.points.push_back({Body::kTractor, 0.0, 3.6, Gains::nested({1.0, 2.0}), 0});
  c.points.push_back({Body::kTrailer, 0.0, 2.0, Gains::nested({4.0, 4.0}), 0});
  c.state_limits.push_back({Ssttr::kPsi, std::numeric_limits<double>::quiet_NaN(), Gains::nested({5.0}), 0});
  c.state_limits.push_back({Ssttr::kV, std::numeric_limits<double>::quiet_NaN(), Gains::nested({5.0}), 0});
  return c;
}

/// The paper's ECBF baseline for the SSTTR: one tractor barrier per obstacle (ρ1 = 3.6 m),
/// declared relative degree 2, coefficient gains K'1 = [1, 2]: h'' + 2h' + h >= 0, i.e.
/// (s + 1)², which is the nested chain [1, 1] (theorem-backed). No trailer barrier, no state
/// limits: exactly the scheme the paper compares against.
inline SafetyFilterConfig ecbf_config(const Ssttr& /*model*/) {
  SafetyFilterConfig c;
  c.points.push_back({Body::kTractor, 0.0, 3.6, Gains::coefficients({1.0, 2.0}), 2});
  return c;
}

}  // namespace mcbf
