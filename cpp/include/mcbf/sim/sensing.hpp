#pragma once
// What the controller is given of the simulated world ([sensing]): the state and the obstacles as
// they were `delay` ago (nothing during the first `delay` of a run), with Gaussian noise truncated at
// `clip` standard deviations (so that a declared bound of clip·σ covers it), and measurements dropped
// at random. Seeded by
// simulation.seed: the same scenario and seed give the same run. Sized at construction; the
// per-sample calls do not allocate.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "mcbf/model/obstacle.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace mcbf {

template <class Model>
class Sensing {
 public:
  using State = typename Model::State;

  /// `num_obstacles`: the scenario's; `substep`: the sample grid the history is kept on.
  Sensing(const Scenario& s, int num_obstacles, double substep)
      : spec_(s.sensing), obstacles_(s.obstacles), rng_(static_cast<uint64_t>(s.simulation.seed)) {
    for (int i = 0; i < Model::kNx; ++i) sigma_[i] = s.sensing.state_noise.of(Model::state_name(i));
    delay_samples_ = static_cast<int>(std::lround(s.sensing.delay / substep));
    history_.assign(delay_samples_ + 1, State::Zero());
    seen_.resize(num_obstacles);
    active_ = s.sensing.any();
  }

  /// True when the world is measured exactly, at once, always (no [sensing]).
  bool exact() const { return !active_; }

  /// The true state at sample k (called at every sample, in order).
  void record(int k, const State& x) { history_[k % history_.size()] = x; }

  /// The measurement at sample k, time t: false when it is dropped, or when there is none yet (the
  /// first `delay` of the run: a measurement that old would describe the time before the start).
  /// Otherwise `x` is the state delay ago with noise, and `obstacles` the scenario's obstacles at
  /// t − delay with noise (valid until the next call).
  bool measure(int k, double t, State& x, ObstacleView& obstacles) {
    if (k < delay_samples_) return false;
    if (spec_.drop_probability > 0.0 && k > delay_samples_ && uniform_(rng_) < spec_.drop_probability) return false;
    x = history_[(k - delay_samples_) % history_.size()];
    for (int i = 0; i < Model::kNx; ++i)
      if (sigma_[i] > 0.0) x[i] += sigma_[i] * truncated_normal();
    const double seen_t = t - spec_.delay;
    for (std::size_t j = 0; j < seen_.size(); ++j) {
      Obstacle o = obstacles_[j].advanced(seen_t);
      if (spec_.obstacle_position_noise > 0.0) {
        o.x += spec_.obstacle_position_noise * truncated_normal();
        o.y += spec_.obstacle_position_noise * truncated_normal();
      }
      if (spec_.obstacle_radius_noise > 0.0)
        o.radius =
            std::max(o.is_disc() ? kMinRadius : 0.0, o.radius + spec_.obstacle_radius_noise * truncated_normal());
      seen_[j] = o;
    }
    obstacles = ObstacleView{seen_.data(), static_cast<int>(seen_.size())};
    return true;
  }

 private:
  static constexpr double kMinRadius = 0.01;  // a disc stays a disc (another shape's growth stays >= 0)
  static constexpr int kMaxRedraws = 64;      // bounded work: past this, the draw is clipped

  /// N(0, 1) conditioned on |n| <= clip (redrawn; clipped after kMaxRedraws, probability < 1e-100).
  double truncated_normal() {
    for (int i = 0; i < kMaxRedraws; ++i) {
      const double n = normal_(rng_);
      if (std::abs(n) <= spec_.clip) return n;
    }
    return std::clamp(normal_(rng_), -spec_.clip, spec_.clip);
  }

  SensingSpec spec_;
  std::vector<Obstacle> obstacles_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  State sigma_ = State::Zero();
  int delay_samples_ = 0;
  std::vector<State> history_;
  std::vector<Obstacle> seen_;
  bool active_ = false;
};

}  // namespace mcbf
