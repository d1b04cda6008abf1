#pragma once
// The simulated vehicle and its clock, as the in-process simulator, mcbf-plant and the soak all run
// it: the model integrated by RK4 at the scenario's sub-step with the applied input held between
// control instants, on a grid of whole microseconds (as LCM's utime carries time, so that a
// lock-step run over LCM sees bit-identical times to the in-process run).

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "mcbf/model/integrate.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace mcbf {

/// The sub-step grid of a run: sample k at t_k = k·substep (rounded to whole microseconds); every
/// `samples_per_control()`-th sample is a control instant.
class PlantClock {
 public:
  /// Throws std::invalid_argument (naming the scenario) unless the sub-step divides `period`.
  PlantClock(const Scenario& scenario, double period) : dt_(scenario.simulation.substep), period_(period) {
    per_control_ = static_cast<int>(std::lround(period / dt_));
    if (per_control_ < 1 || std::abs(per_control_ * dt_ - period) > 1e-9 * period)
      throw std::invalid_argument(scenario.source + ": simulation.substep = " + std::to_string(dt_) +
                                  ": must divide the control period " + std::to_string(period) + " s");
    samples_ = static_cast<int>(std::floor(scenario.simulation.duration / dt_ + 1e-9)) + 1;
  }

  int num_samples() const { return samples_; }
  /// Control instants in the run (the first at k = 0).
  int num_control_steps() const { return (samples_ - 1) / per_control_ + 1; }
  int samples_per_control() const { return per_control_; }
  double substep() const { return dt_; }
  double period() const { return period_; }
  int64_t utime(int k) const { return std::llround(k * dt_ * 1e6); }
  double time(int k) const { return static_cast<double>(utime(k)) / 1e6; }
  bool is_control_instant(int k) const { return k % per_control_ == 0; }

 private:
  double dt_;
  double period_;
  int per_control_ = 1;
  int samples_ = 1;
};

/// The vehicle: its state, advanced one sub-step at a time under the input last applied (zero before
/// the first). A step RK4 refuses (a non-finite result) leaves the state where it was.
template <class Model>
class Plant {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;

  Plant(const Model& model, const State& x0, double substep) : model_(model), x_(x0), dt_(substep) {}

  const State& state() const { return x_; }
  const Input& input() const { return u_; }
  void apply(const Input& u) { u_ = u; }
  void reset(const State& x0) {
    x_ = x0;
    u_.setZero();
  }
  /// One sub-step; false when RK4 refused it.
  bool advance() {
    State next;
    if (rk4_step(model_, x_, u_, dt_, next) != IntegrateStatus::kOk) return false;
    x_ = next;
    return true;
  }

 private:
  Model model_;
  State x_;
  Input u_ = Input::Zero();
  double dt_;
};

}  // namespace mcbf
