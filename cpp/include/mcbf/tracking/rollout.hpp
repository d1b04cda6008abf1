#pragma once
// A forward simulation of the model along the reference path, shifted sideways: what the detour
// planner (detour.hpp) checks its candidates with, and what the MPC then tracks.
//
// The path is the reference's tractor path moved by a lateral offset d(s) (LateralOffset: zero, a
// cosine ramp, a constant offset, a ramp back). A path-following law drives the model along it:
// pure pursuit of a point `lookahead` metres ahead on the shifted path for the steering (within a
// fraction of δ1max and ω1max), the reference's planned speed at the vehicle's place for the speed
// (within fractions of a_max and J_max), and δ2 brought to 0 (the MSTTR's reference has δ2 = 0).
// The model is integrated by RK4, so the samples are a trajectory of the model — states and inputs
// that agree — within its steering, steering-rate and articulation limits wherever the law held.
//
// Storage is sized at construction; run() does not allocate.

#include <algorithm>
#include <cmath>
#include <vector>

#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/tracking/progress.hpp"
#include "mcbf/tracking/reference.hpp"

namespace mcbf {

/// d(s): 0 before s0, a cosine ramp to `offset` over [s0, s1], `offset` over [s1, s2], a cosine ramp
/// back to 0 over [s2, s3], 0 after. Positive = to the left of the path.
struct LateralOffset {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  double offset = 0.0;

  double at(double s) const {
    if (offset == 0.0 || s <= s0 || s >= s3) return 0.0;
    if (s < s1) return offset * 0.5 * (1.0 - std::cos(M_PI * (s - s0) / (s1 - s0)));
    if (s <= s2) return offset;
    return offset * 0.5 * (1.0 + std::cos(M_PI * (s - s2) / (s3 - s2)));
  }
};

/// The reference path's tractor point, heading and planned speed by arc length (from its grid).
template <class Model>
class PathGeometry {
 public:
  explicit PathGeometry(const Reference<Model>& reference) : reference_(reference) {}

  double length() const { return reference_.grid_distance().back(); }

  /// Position, heading and planned speed at arc length s (clamped to the path).
  void at(double s, double& x, double& y, double& heading, double& speed) const {
    const auto& d = reference_.grid_distance();
    const auto& st = reference_.grid_states();
    const int n = static_cast<int>(d.size());
    s = std::clamp(s, 0.0, d.back());
    int i = static_cast<int>(std::upper_bound(d.begin(), d.end(), s) - d.begin()) - 1;
    i = std::clamp(i, 0, n - 2 < 0 ? 0 : n - 2);
    const double span = n > 1 ? d[i + 1] - d[i] : 0.0;
    const double f = span > 0.0 ? (s - d[i]) / span : 0.0;
    const auto& a = st[i];
    const auto& b = st[std::min(i + 1, n - 1)];
    x = a[Model::kX1] + f * (b[Model::kX1] - a[Model::kX1]);
    y = a[Model::kY1] + f * (b[Model::kY1] - a[Model::kY1]);
    heading = a[Model::kTheta] + f * (b[Model::kTheta] - a[Model::kTheta]);
    speed = a[Model::kV] + f * (b[Model::kV] - a[Model::kV]);
  }

  const Reference<Model>& reference() const { return reference_; }

 private:
  const Reference<Model>& reference_;
};

/// The path-following law's settings.
struct RolloutSettings {
  double dt = 0.05;                  ///< integration and sample step [s]
  double lookahead_min = 4.0;        ///< pure-pursuit lookahead at standstill [m]
  double lookahead_per_speed = 0.8;  ///< [s]: the lookahead grows with speed
  double lookahead_max = 10.0;       ///< [m]
  double steering_fraction = 0.75;   ///< of δ1max the law may use (the filter's limit barrier acts near it)
  double rate_fraction = 0.8;        ///< of ω1max (and ω2max) the law may use
  double accel_fraction = 0.8;       ///< of a_max
  double jerk_fraction = 0.8;        ///< of J_max (MSTTR)
  double steer_time_constant = 0.2;  ///< δ1 approaches the pure-pursuit angle with this [s]
};

template <class Model>
struct RolloutLaw;

template <>
struct RolloutLaw<Msttr> {
  /// The input that steers towards δ_des and accelerates towards v_des.
  static Msttr::Input input(const Msttr& m, const RolloutSettings& r, const Msttr::State& x, double delta_des,
                            double v_des, const Msttr::Input& /*previous*/) {
    const MsttrLimits& l = m.params().limits;
    const double a_des =
        std::clamp(1.0 * (v_des - x[Msttr::kV]), -r.accel_fraction * l.a_max, r.accel_fraction * l.a_max);
    const double jerk =
        std::clamp(2.0 * (a_des - x[Msttr::kA]), -r.jerk_fraction * l.jerk_max, r.jerk_fraction * l.jerk_max);
    const double w1 = std::clamp((delta_des - x[Msttr::kDelta1]) / r.steer_time_constant,
                                 -r.rate_fraction * l.omega1_max, r.rate_fraction * l.omega1_max);
    const double w2 =
        std::clamp(-x[Msttr::kDelta2] / 0.5, -r.rate_fraction * l.omega2_max, r.rate_fraction * l.omega2_max);
    return Msttr::Input(jerk, w1, w2);
  }
  static double delta1(const Msttr::State& x, const Msttr::Input&) { return x[Msttr::kDelta1]; }
  static double delta1_max(const Msttr& m) { return m.params().limits.delta1_max; }
  static double l1(const Msttr& m) { return m.params().l1; }
  static double psi_max(const Msttr& m) { return m.params().limits.psi_max; }
};

template <>
struct RolloutLaw<Ssttr> {
  static Ssttr::Input input(const Ssttr& m, const RolloutSettings& r, const Ssttr::State& x, double delta_des,
                            double v_des, const Ssttr::Input& previous) {
    const SsttrLimits& l = m.params().limits;
    const double a = std::clamp(1.0 * (v_des - x[Ssttr::kV]), -r.accel_fraction * l.a_max, r.accel_fraction * l.a_max);
    const double step = r.rate_fraction * l.omega1_max * r.dt;
    const double d = previous[Ssttr::kDelta1] + std::clamp(delta_des - previous[Ssttr::kDelta1], -step, step);
    return Ssttr::Input(a, d);
  }
  static double delta1(const Ssttr::State&, const Ssttr::Input& u) { return u[Ssttr::kDelta1]; }
  static double delta1_max(const Ssttr& m) { return m.params().limits.delta1_max; }
  static double l1(const Ssttr& m) { return m.params().l1; }
  static double psi_max(const Ssttr& m) { return m.params().limits.psi_max; }
};

/// Samples of a rollout: states, the inputs held over each sample step, the rollout's own tractor-path
/// arc length, and each sample's arc length on the reference path.
template <class Model>
struct RolloutSamples {
  std::vector<typename Model::State> states;
  std::vector<typename Model::Input> inputs;
  std::vector<double> distance;  ///< along the rollout's own tractor path [m]
  std::vector<double> path_s;    ///< the sample's place on the reference path [m]
  int count = 0;
  double dt = 0.05;

  explicit RolloutSamples(int capacity = 0) { resize(capacity); }
  void resize(int capacity) {
    states.resize(capacity);
    inputs.resize(capacity);
    distance.resize(capacity);
    path_s.resize(capacity);
  }
  int capacity() const { return static_cast<int>(states.size()); }
  double duration() const { return count > 0 ? (count - 1) * dt : 0.0; }
};

/// Drives the model along the shifted reference path.
template <class Model>
class Rollout {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Law = RolloutLaw<Model>;

  Rollout(const Model& model, const Reference<Model>& reference, const RolloutSettings& settings = {})
      : model_(model), path_(reference), settings_(settings), locator_(3.0, 1.0) {}  // ≤ v·dt a sample

  /// From x0 (with u0 the input applied last: the SSTTR's steering starts there) along the path
  /// shifted by `offset`, until the place on the reference path reaches s_end or the samples are
  /// full; `accept(k, t, x)` is called for every sample (t from the start) and a false ends the
  /// rollout there. Returns false when it ended that way (or the model could not be integrated).
  /// `hint`: the place of x0 on the reference path, to start the windowed search there (< 0: search all).
  template <class Accept>
  bool run(const State& x0, const Input& u0, const LateralOffset& offset, double s_end, RolloutSamples<Model>& out,
           Accept&& accept, const PathLocation* hint = nullptr) {
    const RolloutSettings& r = settings_;
    out.dt = r.dt;
    out.count = 0;
    locator_.reset();
    if (hint != nullptr) locator_.seed(*hint);
    State x = x0;
    Input u = u0;
    double own = 0.0;
    const double l1 = Law::l1(model_), dmax = r.steering_fraction * Law::delta1_max(model_);
    const auto& ref = path_.reference();
    for (int k = 0; k < out.capacity(); ++k) {
      const double s = locator_
                           .locate(x, ref.grid_states(), ref.grid_distance(),
                                   static_cast<int>(ref.grid_states().size()), ref.grid_step())
                           .arc_length;
      // Pure pursuit of the shifted path.
      const double v = x[Model::kV];
      const double look =
          std::clamp(r.lookahead_min + r.lookahead_per_speed * std::abs(v), r.lookahead_min, r.lookahead_max);
      double px, py, heading, speed;
      path_.at(s + look, px, py, heading, speed);
      const double d = offset.at(s + look);
      px -= d * std::sin(heading);
      py += d * std::cos(heading);
      double hx, hy, h_here, v_here;
      path_.at(s, hx, hy, h_here, v_here);
      const double ex = px - x[Model::kX1], ey = py - x[Model::kY1];
      const double dist = std::max(std::hypot(ex, ey), 1e-3);
      const double alpha = std::atan2(ey, ex) - x[Model::kTheta];
      const double kappa = 2.0 * std::sin(alpha) / dist;
      const double delta_des = std::clamp(std::atan(l1 * kappa), -dmax, dmax);
      u = Law::input(model_, r, x, delta_des, v_here, u);
      out.states[k] = x;
      out.inputs[k] = u;
      out.distance[k] = own;
      out.path_s[k] = s;
      out.count = k + 1;
      ++samples_;
      if (!accept(k, k * r.dt, x)) return false;
      if (s >= s_end) return true;
      State next;
      if (rk4_step(model_, x, u, r.dt, next) != IntegrateStatus::kOk) return false;
      own += std::hypot(next[Model::kX1] - x[Model::kX1], next[Model::kY1] - x[Model::kY1]);
      x = next;
    }
    return true;
  }

  const PathGeometry<Model>& path() const { return path_; }
  const RolloutSettings& settings() const { return settings_; }
  /// Samples produced by every run so far (a cost counter).
  long samples() const { return samples_; }

 private:
  Model model_;
  PathGeometry<Model> path_;
  RolloutSettings settings_;
  TrackLocator<Model> locator_;
  long samples_ = 0;
};

}  // namespace mcbf
