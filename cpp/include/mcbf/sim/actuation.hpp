#pragma once
// How the simulated vehicle carries out its commands ([actuation]): each command takes effect `delay`
// after it is issued, and the applied input follows what has taken effect through a first-order lag
// of time constant `lag` (exact for an input held over each sample). Without [actuation] the input a
// command gives is applied at once: the plain zero-order hold. Sized at construction; no allocation
// per sample.

#include <cmath>
#include <vector>

#include "mcbf/scenario/scenario.hpp"

namespace mcbf {

template <class Model>
class Actuation {
 public:
  using Input = typename Model::Input;

  Actuation(const ActuationSpec& spec, double substep) {
    delay_samples_ = static_cast<int>(std::lround(spec.delay / substep));
    commanded_.assign(delay_samples_ + 1, Input::Zero());
    alpha_ = spec.lag > 0.0 ? 1.0 - std::exp(-substep / spec.lag) : 1.0;
  }

  /// The command in force at sample k (the last one issued at or before it; called at every sample,
  /// in order), and the input applied over the sample that follows.
  const Input& step(int k, const Input& command) {
    commanded_[k % commanded_.size()] = command;
    const Input& effective = k >= delay_samples_ ? commanded_[(k - delay_samples_) % commanded_.size()] : zero_;
    applied_ = alpha_ == 1.0 ? effective : Input(applied_ + alpha_ * (effective - applied_));
    return applied_;
  }

 private:
  int delay_samples_ = 0;
  double alpha_ = 1.0;
  std::vector<Input> commanded_;
  Input applied_ = Input::Zero();
  Input zero_ = Input::Zero();
};

}  // namespace mcbf
