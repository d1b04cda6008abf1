#pragma once
// The commands a controller issued lately, with their times: what a delayed actuator is applying
// now, and the state a command will act on once the delay has passed (consistency.hpp, and the
// controller's delay compensation). Fixed size; no allocation.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "mcbf/model/integrate.hpp"

namespace mcbf {

template <class Model, int N = 16>
class CommandHistory {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  static constexpr int kCapacity = N;

  void reset() { size_ = 0; }

  /// The command issued at time t (times in order).
  void push(double t, const Input& u) {
    head_ = (head_ + 1) % N;
    t_[head_] = t;
    u_[head_] = u;
    size_ = std::min(size_ + 1, N);
  }

  int size() const { return size_; }
  const Input& latest() const { return u_[head_]; }
  double latest_time() const { return t_[head_]; }

  /// The command in force at time s when each takes effect `delay` after it is issued: the last one
  /// issued at or before s − delay (zero before the first; the oldest remembered if older than all).
  /// `until`: when the next command takes effect (+inf if none is known).
  Input in_force(double s, double delay, double* until = nullptr) const {
    double next = std::numeric_limits<double>::infinity();
    for (int k = 0; k < size_; ++k) {
      const int i = index(k);
      if (t_[i] + delay <= s + kTimeTolerance) {
        if (until) *until = next;
        return u_[i];
      }
      next = t_[i] + delay;
    }
    if (until) *until = next;
    return size_ == N ? u_[index(N - 1)] : Input::Zero();
  }

  /// The largest change |latest − u_k|, per input, over the commands issued at or after t0 (and the
  /// zero input before the first command, when t0 reaches before it).
  Input largest_change_since(double t0) const {
    Input change = Input::Zero();
    if (size_ == 0) return change;
    const Input& u = latest();
    int k = 1;
    for (; k < size_; ++k) {
      const int i = index(k);
      if (t_[i] < t0 - kTimeTolerance) return change;
      change = change.cwiseMax((u - u_[i]).cwiseAbs());
    }
    if (size_ < N) change = change.cwiseMax(u.cwiseAbs());  // before the first command: nothing applied
    return change;
  }

  /// The state at `end` from x at `from`, under the commands in force in between (each taking effect
  /// `delay` after it was issued): RK4 in steps of at most `step`, split where the input changes.
  State predict(const Model& model, const State& x, double from, double end, double delay, double step = 0.025) const {
    State y = x;
    double s = from;
    for (int piece = 0; piece <= N && s < end - kTimeTolerance; ++piece) {
      double until = end;
      const Input u = in_force(s, delay, &until);
      const double stop = std::min(until, end);
      if (!(stop > s)) break;
      const int n = std::max(1, static_cast<int>(std::ceil((stop - s) / step - 1e-9)));
      for (int i = 0; i < n; ++i) y = rk4_step(model, y, u, (stop - s) / n);
      s = stop;
    }
    return y;
  }

 private:
  static constexpr double kTimeTolerance = 1e-9;
  int index(int k) const { return (head_ - k + N) % N; }  // k = 0: the latest

  std::array<double, N> t_{};
  std::array<Input, N> u_{};
  int head_ = 0, size_ = 0;
};

}  // namespace mcbf
