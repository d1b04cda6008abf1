#pragma once
// From a scenario (plain data read from TOML) to the configurations of the components: the model,
// the reference planner, the LTV-MPC and the safety filter for a chosen scheme. Configuration time
// only: allocates and throws std::invalid_argument naming the scenario key on bad combinations.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/cbf/barrier.hpp"
#include "mcbf/cbf/config.hpp"
#include "mcbf/cbf/gains.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/tracking/detour.hpp"
#include "mcbf/tracking/mpc.hpp"
#include "mcbf/tracking/reference.hpp"

namespace mcbf {

/// Per-model facts the mapping needs.
template <class Model>
struct ScenarioModel;

template <>
struct ScenarioModel<Msttr> {
  static constexpr ModelKind kKind = ModelKind::kMsttr;
  static Msttr make(const Scenario& s) { return Msttr(s.vehicle); }
  /// The simulated vehicle: [vehicle] with [plant]'s differences.
  static Msttr make_plant(const Scenario& s) { return Msttr(plant_params(s)); }
  static const BodyGains& gains(const Scenario& s) { return s.safety.msttr_gains; }
  static const MpcWeights& weights(const Scenario& s) { return s.mpc.msttr; }
};

template <>
struct ScenarioModel<Ssttr> {
  static constexpr ModelKind kKind = ModelKind::kSsttr;
  static Ssttr make(const Scenario& s) { return Ssttr(ssttr_params(s.vehicle)); }
  static Ssttr make_plant(const Scenario& s) { return Ssttr(ssttr_params(plant_params(s))); }
  static const BodyGains& gains(const Scenario& s) { return s.safety.ssttr_gains; }
  static const MpcWeights& weights(const Scenario& s) { return s.mpc.ssttr; }
};

inline ReferenceConfig reference_config(const Scenario& s) {
  ReferenceConfig c;
  c.start = Pose2<double>{s.reference.start[0], s.reference.start[1], s.reference.start[2]};
  for (const PathSegmentSpec& seg : s.reference.segments)
    c.segments.push_back(seg.is_arc() ? PathSegment::make_arc(seg.arc_radius, seg.turn_deg * M_PI / 180.0)
                                      : PathSegment::make_line(seg.line));
  c.speed = s.reference.speed;
  c.initial_speed = s.reference.initial_speed;
  c.transition_length = s.reference.transition_length;
  c.stop_at_end = s.reference.stop_at_end;
  return c;
}

template <class Model>
LtvMpcSettings<Model> mpc_settings(const Scenario& s) {
  const MpcWeights& w = ScenarioModel<Model>::weights(s);
  auto diag = [&](const std::vector<double>& v, int n, const char* key) {
    if (static_cast<int>(v.size()) != n)
      throw std::invalid_argument(s.source + ": mpc." + Model::kName + "." + key + ": expected " + std::to_string(n) +
                                  " numbers, got " + std::to_string(v.size()));
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = v[i];
    return d;
  };
  LtvMpcSettings<Model> m;
  m.ts = s.mpc.ts;
  m.q = diag(w.q, Model::kNx, "q").asDiagonal();
  m.p = diag(w.p, Model::kNx, "p").asDiagonal();
  m.r = diag(w.r, Model::kNu, "r").asDiagonal();
  m.qp.max_iterations = s.mpc.qp_max_iterations;
  // Progress-indexed, the reference's speed is the most the vehicle drives (the paper's time-indexed
  // MPC has v_max only).
  if (s.reference.mode == ReferenceMode::kProgress) m.speed_cap = s.progress.speed_margin;
  return m;
}

/// [safety.uncertainty] as the filter's DeclaredUncertainty: the position bound is the Euclidean norm
/// of the x1 and y1 bounds.
inline DeclaredUncertainty declared_uncertainty(const UncertaintySpec& s) {
  DeclaredUncertainty u;
  if (s.l1) {
    u.l1_low = (*s.l1)[0];
    u.l1_high = (*s.l1)[1];
  }
  if (s.l2) {
    u.l2_low = (*s.l2)[0];
    u.l2_high = (*s.l2)[1];
  }
  u.position = std::hypot(s.state.of("x1"), s.state.of("y1"));
  u.heading = s.state.of("theta");
  u.articulation = s.state.of("psi");
  u.speed = s.state.of("v");
  u.obstacle_position = s.obstacle_position;
  u.obstacle_radius = s.obstacle_radius;
  u.delay = s.delay;
  u.measurement_delay = s.measurement_delay;
  u.footprint = s.footprint;
  return u;
}

/// The safety filter's configuration for `scheme` (kNone gives an empty configuration), its points
/// resolve_covering(s)'s (scenario/covering.hpp: the covering proved to hold every box):
///  multi-cbf: every point with its body's gains for its own relative degree in the scenario's gain
///            form and the speed term where its row cannot brake (none with the paper's covering: the
///            paper's barriers exactly), and (state_limits = true) the state-limit barriers of the model;
///  ecbf:      the paper's SSTTR baseline: ecbf_covering(s)'s tractor points, declared relative degree
///            2, the coefficients ecbf_gains (K'1), no trailer barrier (the trailer is not protected)
///            and no state limits.
template <class Model>
SafetyFilterConfig filter_config(const Scenario& s, const Model& model, SafetyScheme scheme) {
  SafetyFilterConfig c;
  if (scheme == SafetyScheme::kNone) {
    c.protected_bodies.fill(false);
    return c;
  }
  c.slack_penalty = s.safety.slack_weight;
  c.qp.max_iterations = s.safety.qp_max_iterations;
  c.uncertainty = declared_uncertainty(s.safety.uncertainty);
  // The backup check holds each answer for the filter's period, on the plant's sub-step (exact for the
  // simulated plant; a vehicle's own integration step when it runs elsewhere).
  c.backup.enabled = s.safety.backup.enabled;
  c.backup.period = s.safety.period > 0.0 ? s.safety.period : s.mpc.ts;
  c.backup.substep = s.safety.backup.substep > 0.0 ? s.safety.backup.substep : s.simulation.substep;
  c.backup.horizon = s.safety.backup.horizon;
  c.backup.stop_speed = s.safety.backup.stop_speed;
  const std::string where = s.source + ": safety";
  if (scheme == SafetyScheme::kEcbf) {
    const Gains k = Gains::coefficients(s.safety.ecbf_gains, where + ".ecbf_gains");
    for (const BarrierPointSpec& p : ecbf_covering(s)) c.points.push_back({p.body, p.offset, p.clearance, k, 2});
    c.protected_bodies[static_cast<int>(Body::kTrailer)] = false;
    return c;
  }
  const BodyGains& gains = ScenarioModel<Model>::gains(s);
  const std::string gains_key = where + ".gains." + Model::kName + ".";
  // The paper's covering keeps the paper's barriers exactly: no speed term.
  const double speed_weight = s.safety.covering.kind == CoveringKind::kPaper ? 0.0 : s.safety.speed_weight;
  const Gains::Form form = s.safety.gain_form == GainForm::kNested ? Gains::Form::kNested : Gains::Form::kCoefficients;
  for (const BarrierPointSpec& p : resolve_covering(s))
    c.points.push_back(
        point_barrier(model, p.body, p.offset, p.clearance, gains, form, speed_weight, gains_key + body_name(p.body)));
  if (s.safety.state_limits) {
    for (const StateLimitSpec& d : default_state_limits(model)) {
      StateLimitSpec spec = d;
      if (!s.safety.state_limit_gains.empty()) {
        // One nested gain per level, shared by every state limit: a limit of relative degree r
        // (that of the default configuration, verified again by the filter's AD) uses the first r.
        const int r = spec.gains.degree();
        const std::vector<double>& g = s.safety.state_limit_gains;
        if (static_cast<int>(g.size()) < r)
          throw std::invalid_argument(where + ".state_limit_gains: " + std::string(Model::state_name(d.index)) +
                                      " has relative degree " + std::to_string(r) + ", expected at least " +
                                      std::to_string(r) + " gains, got " + std::to_string(g.size()));
        spec.gains = Gains::nested(std::vector<double>(g.begin(), g.begin() + r), where + ".state_limit_gains");
        spec.declared_degree = r;
      }
      c.state_limits.push_back(spec);
    }
  }
  return c;
}

/// The detour planner's settings ([detour]).
inline DetourSettings detour_settings(const Scenario& s) {
  DetourSettings d;
  d.enabled = s.detour.enabled;
  d.offsets = s.detour.offsets;
  d.trigger_depth = s.detour.trigger_depth;
  d.level_sets = s.detour.level_sets;
  d.candidates_per_step = s.detour.candidates_per_step;
  d.max_curvature = s.detour.max_curvature;
  d.lookahead = s.detour.lookahead;
  d.check_period = s.detour.check_period;
  d.margin = s.detour.margin;
  d.rejoin = s.detour.rejoin;
  return d;
}

/// The points the detour planner keeps clear: the safety filter's barrier points (none without a
/// filter: then there is nothing to plan around), each with the clearance the filter holds it to —
/// raised by the declared uncertainty's margins, the delay's at `speed` — and its speed term.
template <class Model>
std::vector<ClearancePoint> clearance_points(const SafetyFilterConfig& c, const Model& model, double speed) {
  std::vector<ClearancePoint> out;
  const DeclaredUncertainty& u = c.uncertainty;
  for (const PointBarrierSpec& p : c.points) {
    // The filter's inflated clearance at the reference speed; an obstacle's own speed is the
    // planner's business (it moves the obstacles along its rollouts).
    const double clearance =
        u.any()
            ? inflated_clearance(p.clearance, static_point_margin(model.params().l2, p.body, p.offset, u), u,
                                 delay_speed_bound(model, speed, u) * point_speed_factor(model, p.body, p.offset, u),
                                 0.0, u.obstacle_position + u.obstacle_radius)
            : p.clearance;
    // With the filter's speed term, which the planner applies at each sample's own speed.
    out.push_back({p.body, p.offset, clearance, p.speed_weight});
  }
  return out;
}

/// The initial state of a scenario: the reference's state at t = 0, moved by the [initial] offsets.
template <class Model>
typename Model::State initial_state(const InitialSpec& i, const Reference<Model>& reference) {
  typename Model::State x = reference.state(0.0);
  const double h = x[Model::kTheta];
  x[Model::kX1] += i.longitudinal_offset * std::cos(h) - i.lateral_offset * std::sin(h);
  x[Model::kY1] += i.longitudinal_offset * std::sin(h) + i.lateral_offset * std::cos(h);
  x[Model::kTheta] += i.heading_offset;
  if (i.speed) x[Model::kV] = *i.speed;
  if (i.psi) x[Model::kPsi] = *i.psi;
  return x;
}
template <class Model>
typename Model::State initial_state(const Scenario& s, const Model& /*model*/, const Reference<Model>& reference) {
  return initial_state(s.initial, reference);
}

}  // namespace mcbf
