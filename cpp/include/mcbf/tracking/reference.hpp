#pragma once
// The reference trajectory (x_r(t), u_r(t)) that the MPC tracks: an exact trajectory of the model.
//
// Construction plans a line/arc/clothoid path (path.hpp) and a jerk-limited speed profile
// (speed_profile.hpp), then INTEGRATES THE MODEL under a reference input that is constant over each
// cell of a uniform grid (t_i = i·dt). The states are therefore not a geometric curve dressed up as
// a state: they are what the vehicle does under u_r, so ψ_r follows its own ODE and every state
// stays consistent with every other. The inputs are chosen cell by cell from the integrated state,
// so nothing drifts:
//   MSTTR  u_r = [J, ω1, 0] (δ2_r = 0): J from the speed profile; ω1 such that δ1 reaches
//          atan(l1·κ(s)) at the end of the cell (δ1 is linear in t, so this is exact);
//   SSTTR  u_r = [a, δ1]: a is the cell's mean acceleration of the jerk-limited profile (speed exact
//          at grid instants); tan δ1 = l1·(θ_path(s_{i+1}) − θ_i)/Δs_i, which makes the heading exact
//          at grid instants (θ̇ = v tanδ1/l1 with constant δ1 integrates to Δθ = tanδ1·Δs/l1).
// The model is integrated with RK4 at dt/substeps; the error of that integration (~1e-12 at the
// defaults) is what "exact" means here. sample(t) between grid instants integrates from the grid
// instant before t under the held input with the same sub-step, so it is as exact as the grid.
// Before t = 0 the start is returned; after the end the final pose is held (v = 0, a = 0, u = 0),
// which is an equilibrium of both models.
//
// With stop_at_end = false the vehicle keeps cruising run_out_time past the end of the path (on the
// final curvature) and then stops, so the trajectory still ends at rest.

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/model/body.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/tracking/path.hpp"
#include "mcbf/tracking/speed_profile.hpp"

namespace mcbf {

/// Everything that defines a reference. Maps one to one onto the scenario file's [reference] table
/// (turn_deg → PathSegment::turn in radians); the rest are the planner's own settings.
struct ReferenceConfig {
  Pose2<double> start{};                ///< start pose of the tractor's reference point
  std::vector<PathSegment> segments;    ///< at least one
  double speed = 4.0;                   ///< cruise speed [m/s]
  double initial_speed = 4.0;           ///< speed at t = 0 [m/s]
  double transition_length = 0.0;       ///< clothoid length [m]; 0 = the shortest the ω1 limit allows
  bool stop_at_end = true;              ///< brake to rest at the end of the path
  double run_out_time = 20.0;           ///< without stop_at_end: cruise this long past the end [s]
  double grid_step = 0.01;              ///< cell of the piecewise-constant reference input [s]
  int substeps = 2;                     ///< RK4 steps per cell
  double steering_rate_fraction = 0.5;  ///< share of ω1max the path may use (the rest: the tracker's)
  double accel_fraction = 0.5;          ///< share of a_max the speed profile may use
  double jerk_fraction = 0.5;           ///< share of J_max the speed profile may use
};

namespace detail {

/// Per-model choices of the planner: limits, the steady initial state and the input of a cell.
template <class Model>
struct ReferenceModel;

template <>
struct ReferenceModel<Msttr> {
  static double l1(const Msttr& m) { return m.params().l1; }
  static double l2(const Msttr& m) { return m.params().l2; }
  static const MsttrLimits& limits(const Msttr& m) { return m.params().limits; }
  static Msttr::State initial(const Msttr& m, const Pose2<double>& p, double v, double kappa) {
    Msttr::State x;
    x << p.x, p.y, v, 0.0, p.heading, std::asin(m.params().l2 * kappa), std::atan(m.params().l1 * kappa), 0.0;
    return x;
  }
  /// jerk: the profile's jerk in the cell; target_kappa: κ at the distance reached at the cell's end.
  static Msttr::Input cell_input(const Msttr& m, const Msttr::State& x, double jerk, double /*mean_accel*/,
                                 double target_kappa, double /*target_heading*/, double /*ds*/, double dt,
                                 const Msttr::Input& /*previous*/) {
    const double delta_end = std::atan(m.params().l1 * target_kappa);
    return Msttr::Input(jerk, (delta_end - x[Msttr::kDelta1]) / dt, 0.0);
  }
  static Msttr::Input initial_input(const Msttr&, double) { return Msttr::Input::Zero(); }
  static void settle(Msttr::State& x) {
    x[Msttr::kV] = 0.0;
    x[Msttr::kA] = 0.0;
  }
};

template <>
struct ReferenceModel<Ssttr> {
  static double l1(const Ssttr& m) { return m.params().l1; }
  static double l2(const Ssttr& m) { return m.params().l2; }
  static const SsttrLimits& limits(const Ssttr& m) { return m.params().limits; }
  static Ssttr::State initial(const Ssttr& m, const Pose2<double>& p, double v, double kappa) {
    Ssttr::State x;
    x << p.x, p.y, v, p.heading, std::asin(m.params().l2 * kappa);
    return x;
  }
  static Ssttr::Input cell_input(const Ssttr& m, const Ssttr::State& x, double /*jerk*/, double mean_accel,
                                 double target_kappa, double target_heading, double ds, double /*dt*/,
                                 const Ssttr::Input& previous) {
    // Standing still the heading cannot change: keep the wheel where it was.
    const double delta =
        ds > 1e-9 ? std::atan(m.params().l1 * (target_heading - x[Ssttr::kTheta]) / ds) : previous[Ssttr::kDelta1];
    (void)target_kappa;
    return Ssttr::Input(mean_accel, delta);
  }
  static Ssttr::Input initial_input(const Ssttr& m, double kappa) {
    return Ssttr::Input(0.0, std::atan(m.params().l1 * kappa));
  }
  static void settle(Ssttr::State& x) { x[Ssttr::kV] = 0.0; }
};

}  // namespace detail

/// A planned reference trajectory of `Model` (Msttr or Ssttr). Built once (heap use there);
/// sample() is allocation-free and bounded (at most `substeps` RK4 steps).
template <class Model>
class Reference {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;

  /// Plans and integrates. Throws std::invalid_argument naming `where`.key (e.g.
  /// "reference.segments[1].arc_radius = 3: needs |δ1| = 0.69 rad > ...") for any unusable setting.
  Reference(const Model& model, const ReferenceConfig& config, const std::string& where = "reference")
      : model_(model), config_(config), path_(make_path(model, config, where)) {
    using Traits = detail::ReferenceModel<Model>;
    const auto& lim = Traits::limits(model);
    SpeedProfileConfig sp;
    sp.initial_speed = config.initial_speed;
    sp.cruise_speed = config.speed;
    sp.accel_max = config.accel_fraction * lim.a_max;
    sp.jerk_max = config.jerk_fraction * jerk_limit(lim);
    sp.distance = path_.length() + (config.stop_at_end ? 0.0 : config.speed * config.run_out_time);
    sp.dt = config.grid_step;
    const SpeedProfile profile(sp, where);
    dt_ = config.grid_step;
    h_ = dt_ / config.substeps;
    const int n = profile.num_cells();
    states_.resize(n + 1);
    inputs_.resize(n);
    distance_.resize(n + 1);
    State x = Traits::initial(model, config.start, config.initial_speed, path_.initial_curvature());
    states_[0] = x;
    double s = 0.0;
    distance_[0] = 0.0;
    Input previous = Traits::initial_input(model, path_.initial_curvature());
    for (int i = 0; i < n; ++i) {
      // Distance covered in the cell, in closed form from the profile (v, a, J at the cell's start).
      const double v = profile.speed(i), a = profile.accel(i), j = profile.jerk(i);
      const double mean_accel = (profile.speed(i + 1) - v) / dt_;
      const double ds = std::is_same<Model, Ssttr>::value ? v * dt_ + 0.5 * mean_accel * dt_ * dt_
                                                          : v * dt_ + 0.5 * a * dt_ * dt_ + j * dt_ * dt_ * dt_ / 6.0;
      const double s_next = s + ds;
      Input u = Traits::cell_input(model, x, j, mean_accel, path_.curvature(s_next), path_.heading(s_next), ds, dt_,
                                   previous);
      inputs_[i] = u;
      for (int k = 0; k < config.substeps; ++k) x = rk4_step(model, x, u, h_);
      s = s_next;
      states_[i + 1] = x;
      distance_[i + 1] = s;
      previous = u;
    }
    // The profile ends at rest; remove the round-off so that the held final state is an equilibrium.
    Traits::settle(states_[n]);
    final_state_ = states_[n];
  }

  /// x_r(t) and u_r(t); u_r is the input held over the cell that contains t.
  void sample(double t, State& x, Input& u) const {
    if (!(t > 0.0)) {  // also catches NaN: the start is the only safe answer
      x = states_.front();
      u = inputs_.empty() ? Input::Zero() : inputs_.front();
      return;
    }
    const double cells = t / dt_;
    if (cells >= static_cast<double>(inputs_.size())) {
      x = final_state_;
      u = Input::Zero();
      return;
    }
    const int i = static_cast<int>(cells);
    u = inputs_[i];
    x = states_[i];
    const double tau = t - i * dt_;
    if (tau <= 0.0) return;
    // The same sub-step as the grid (the last one shortened), so sample(t_i + dt) = states_[i+1].
    int m = static_cast<int>(std::ceil(tau / h_ - 1e-9));
    if (m < 1) m = 1;
    if (m > config_.substeps) m = config_.substeps;
    const double h = tau / m;
    for (int k = 0; k < m; ++k) x = rk4_step(model_, x, u, h);
  }
  State state(double t) const {
    State x;
    Input u;
    sample(t, x, u);
    return x;
  }
  Input input(double t) const {
    State x;
    Input u;
    sample(t, x, u);
    return u;
  }

  /// Time at which the reference comes to rest [s].
  double duration() const { return dt_ * static_cast<double>(inputs_.size()); }
  double grid_step() const { return dt_; }
  int num_cells() const { return static_cast<int>(inputs_.size()); }
  /// Grid values: states at t_i (i = 0..num_cells()), inputs over cell i, planned distance at t_i.
  const std::vector<State>& grid_states() const { return states_; }
  const std::vector<Input>& grid_inputs() const { return inputs_; }
  const std::vector<double>& grid_distance() const { return distance_; }
  const Path& path() const { return path_; }
  const Model& model() const { return model_; }
  const ReferenceConfig& config() const { return config_; }

 private:
  static double jerk_limit(const MsttrLimits& l) { return l.jerk_max; }
  // The SSTTR has no jerk state; its profile still limits jerk, at the MSTTR's default J_max, so the
  // two models get comparable references.
  static double jerk_limit(const SsttrLimits&) { return MsttrLimits{}.jerk_max; }

  static Path make_path(const Model& model, const ReferenceConfig& c, const std::string& where) {
    using Traits = detail::ReferenceModel<Model>;
    auto bad = [&](const std::string& key, double value, const std::string& expected) {
      throw std::invalid_argument(where + "." + key + " = " + std::to_string(value) + ": expected " + expected);
    };
    const auto& lim = Traits::limits(model);
    if (!std::isfinite(c.start.x)) bad("start[0]", c.start.x, "a finite number");
    if (!std::isfinite(c.start.y)) bad("start[1]", c.start.y, "a finite number");
    if (!std::isfinite(c.start.heading)) bad("start[2]", c.start.heading, "a finite number");
    if (!(std::isfinite(c.speed) && c.speed > 0.0 && c.speed <= lim.v_max))
      bad("speed", c.speed, "a number in (0, v_max = " + std::to_string(lim.v_max) + "]");
    if (!(std::isfinite(c.initial_speed) && c.initial_speed >= 0.0 && c.initial_speed <= lim.v_max))
      bad("initial_speed", c.initial_speed, "a number in [0, v_max = " + std::to_string(lim.v_max) + "]");
    if (!(std::isfinite(c.grid_step) && c.grid_step > 0.0 && c.grid_step <= 0.1))
      bad("grid_step", c.grid_step, "a number in (0, 0.1] s");
    if (c.substeps < 1 || c.substeps > 100) bad("substeps", c.substeps, "an integer in [1, 100]");
    if (!(std::isfinite(c.run_out_time) && c.run_out_time >= 0.0)) bad("run_out_time", c.run_out_time, "a number >= 0");
    auto fraction = [&](const char* key, double f) {
      if (!(std::isfinite(f) && f > 0.0 && f <= 1.0)) bad(key, f, "a fraction in (0, 1]");
    };
    fraction("steering_rate_fraction", c.steering_rate_fraction);
    fraction("accel_fraction", c.accel_fraction);
    fraction("jerk_fraction", c.jerk_fraction);
    PathLimits pl;
    pl.l1 = Traits::l1(model);
    pl.l2 = Traits::l2(model);
    pl.delta1_max = lim.delta1_max;
    pl.omega1_max = lim.omega1_max;
    pl.psi_max = lim.psi_max;
    pl.speed = std::max(c.speed, c.initial_speed);
    pl.rate_fraction = c.steering_rate_fraction;
    return Path(c.start.heading, c.segments, pl, c.transition_length, where);
  }

  Model model_;
  ReferenceConfig config_;
  Path path_;
  double dt_ = 0.01, h_ = 0.005;
  std::vector<State> states_;
  std::vector<Input> inputs_;
  std::vector<double> distance_;
  State final_state_;
};

}  // namespace mcbf
