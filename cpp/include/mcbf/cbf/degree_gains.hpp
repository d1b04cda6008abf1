#pragma once
// A body's point-barrier gains per relative degree, and the defaults for each model.
//
// A point's relative degree depends on where it sits on its body (on the MSTTR the tractor's rear
// axle has degree 3, a point ahead of it 2: δ1 enters its velocity), so each body has gains for every
// degree its points may have; a point takes the list of its own degree. Defaults (nested gains,
// docs/covering.md says how they were chosen):
//   MSTTR  tractor: the paper's K1 = [1, 2, 2] at the rear axle (degree 3), its first two levels
//          [1, 2] off the axle (degree 2); trailer: the paper's K2 = [4, 4] (degree 2).
//   SSTTR  tractor: [1, 2] at the rear axle (degree 2: the MSTTR's first two levels), [1] off it
//          (degree 1: tan δ1 is an input and moves the point at once); trailer [0.5, 0.5]: it has no
//          steering of its own and acts only through the tractor's |a| <= 1 m/s² and steering across
//          the hitch, where [1, 2] or [4, 4] leave the QP infeasible and collide in the 90° turn.
// Configuration-time only (std::vector).

#include <array>
#include <initializer_list>
#include <vector>

#include "mcbf/model/body.hpp"

namespace mcbf {

/// Barrier gains of one body, one list per relative degree (index r − 1: r gains; empty: none given).
struct DegreeGains {
  std::array<std::vector<double>, 3> by_degree;
  /// The gains for degree r, or nullptr when none are given.
  const std::vector<double>* of(int r) const {
    return r >= 1 && r <= static_cast<int>(by_degree.size()) && !by_degree[r - 1].empty() ? &by_degree[r - 1] : nullptr;
  }
  void set(const std::vector<double>& gains) { by_degree.at(gains.size() - 1) = gains; }
  /// The lists given, each for the degree its length is.
  static DegreeGains of_lists(std::initializer_list<std::vector<double>> lists) {
    DegreeGains g;
    for (const std::vector<double>& l : lists) g.set(l);
    return g;
  }
};

/// Barrier gains of one model, per body and relative degree.
struct BodyGains {
  DegreeGains tractor, trailer;
  const DegreeGains& of(Body b) const { return b == Body::kTractor ? tractor : trailer; }
};

/// The MSTTR's default gains (nested).
inline BodyGains msttr_default_gains() {
  return BodyGains{DegreeGains::of_lists({{1.0, 2.0}, {1.0, 2.0, 2.0}}), DegreeGains::of_lists({{4.0, 4.0}})};
}

/// The SSTTR's default gains (nested).
inline BodyGains ssttr_default_gains() {
  return BodyGains{DegreeGains::of_lists({{1.0}, {1.0, 2.0}}), DegreeGains::of_lists({{0.5, 0.5}})};
}

/// γ [s²] of the speed term h − γ v² on the points whose rows could steer but not brake (config.hpp).
constexpr double kDefaultSpeedWeight = 1.0;

}  // namespace mcbf
