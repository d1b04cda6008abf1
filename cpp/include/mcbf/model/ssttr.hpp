#pragma once
// Single-steering tractor-trailer (SSTTR): the MSTTR with δ2 = 0, read as in docs/paper-notes.md.
//   state x = [x1, y1, v, θ, ψ], physical input u = [a, δ1]
//   ẋ1 = v cosθ, ẏ1 = v sinθ, v̇ = a, θ̇ = v/l1 tanδ1, ψ̇ = v/l1 tanδ1 − v/l2 sinψ.
// The steering angle enters through tanδ1 only, so with the affine input w = [a, tanδ1] the model
// is exactly input-affine: an exact change of variable, |w2| <= tan δ1max ⇔ |δ1| <= δ1max.
// The steering rate |δ̇1| <= ω1max is a rate limit between control periods (the MPC enforces it).

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mcbf/model/body.hpp"

namespace mcbf {

/// Magnitude limits (Table 1, SSTTR column; ψmax taken from the MSTTR column).
struct SsttrLimits {
  double v_max = 20.0;        ///< m/s
  double a_max = 1.0;         ///< m/s², an input here
  double psi_max = 0.784;     ///< rad
  double delta1_max = 0.784;  ///< rad, an input here
  double omega1_max = 1.5;    ///< rad/s, the rate limit on δ1
};

struct SsttrParams {
  double l1 = 2.5;
  double l2 = 5.5;
  SsttrLimits limits{};
  Footprint tractor = default_tractor_footprint();
  Footprint trailer = default_trailer_footprint();
};

/// The SSTTR's sizes and the names of its state and input indices.
struct SsttrLayout : StateSpace<5, 2> {
  enum StateIndex : int { kX1 = 0, kY1, kV, kTheta, kPsi };
  enum InputIndex : int { kAccel = 0, kDelta1 };
  /// The input that brakes (for barriers that need braking authority).
  static constexpr int kLongitudinalInput = kAccel;
};

/// The SSTTR; f and G are those of the affine input w = [a, tanδ1].
class Ssttr : public SsttrLayout, public TractorTrailerBodies<Ssttr, SsttrLayout> {
 public:
  static constexpr const char* kName = "ssttr";
  /// Index of the affine input tanδ1 (same slot as δ1).
  static constexpr int kTanDelta1 = kDelta1;

  explicit Ssttr(const SsttrParams& params = {}) : p_(params) { validate(p_); }

  const SsttrParams& params() const { return p_; }

  static void validate(const SsttrParams& p) {
    const auto positive = [](const char* key, double value) { require_positive("ssttr", key, value); };
    positive("l1", p.l1);
    positive("l2", p.l2);
    positive("limits.v_max", p.limits.v_max);
    positive("limits.a_max", p.limits.a_max);
    positive("limits.psi_max", p.limits.psi_max);
    positive("limits.delta1_max", p.limits.delta1_max);
    positive("limits.omega1_max", p.limits.omega1_max);
    if (p.limits.delta1_max >= M_PI / 2 || p.limits.psi_max >= M_PI / 2)
      throw std::invalid_argument("ssttr.limits: steering and articulation limits must be < pi/2 rad");
    p.tractor.validate("ssttr.tractor");
    p.trailer.validate("ssttr.trailer");
  }

  /// Drift f(x).
  template <class S>
  StateT<S> drift(const StateT<S>& x) const {
    using std::cos;
    using std::sin;
    StateT<S> f;
    f[kX1] = x[kV] * cos(x[kTheta]);
    f[kY1] = x[kV] * sin(x[kTheta]);
    f[kV] = S(0.0);
    f[kTheta] = S(0.0);
    f[kPsi] = -x[kV] * sin(x[kPsi]) / p_.l2;
    return f;
  }

  /// G(x) for the affine input w = [a, tanδ1].
  template <class S>
  InputMatrixT<S> input_matrix(const StateT<S>& x) const {
    InputMatrixT<S> g;
    for (int i = 0; i < kNx; ++i)
      for (int j = 0; j < kNu; ++j) g(i, j) = S(0.0);
    g(kV, kAccel) = S(1.0);
    g(kTheta, kTanDelta1) = x[kV] / p_.l1;
    g(kPsi, kTanDelta1) = x[kV] / p_.l1;
    return g;
  }

  /// F(x, u) with the physical input u = [a, δ1].
  template <class S>
  StateT<S> dynamics(const StateT<S>& x, const InputT<S>& u) const {
    using std::tan;
    StateT<S> dx = drift(x);
    const S yaw_rate = x[kV] * tan(u[kDelta1]) / p_.l1;
    dx[kV] += u[kAccel];
    dx[kTheta] += yaw_rate;
    dx[kPsi] += yaw_rate;
    return dx;
  }

  /// What the dynamics take from the steering alone: tan δ1 (of the input).
  struct Steering {
    double tan_d1 = 0.0;
  };
  /// δ1 is an input: held with it, its factor holds at every RK4 stage.
  static bool holds_steering(const Input& /*u*/) { return true; }
  Steering steering(const State& /*x*/, const Input& u) const { return {std::tan(u[kDelta1])}; }
  /// dynamics(x, u) with the steering's factor given: the same, bit for bit, where s = steering(x, u).
  State dynamics(const State& x, const Input& u, const Steering& s) const {
    State dx = drift(x);
    const double yaw_rate = x[kV] * s.tan_d1 / p_.l1;
    dx[kV] += u[kAccel];
    dx[kTheta] += yaw_rate;
    dx[kPsi] += yaw_rate;
    return dx;
  }

  /// w = [a, tanδ1].
  Input affine_input(const Input& u) const { return Input(u[kAccel], std::tan(u[kDelta1])); }
  /// u = [a, atan w2].
  Input physical_input(const Input& w) const { return Input(w[kAccel], std::atan(w[kTanDelta1])); }

  /// Analytic Jacobians ∂F/∂x and ∂F/∂u at (x, u) for the physical input.
  void jacobians(const State& x, const Input& u, StateMatrix& dfdx, InputMatrix& dfdu) const {
    const double v = x[kV], th = x[kTheta];
    const double t1 = std::tan(u[kDelta1]);
    dfdx.setZero();
    dfdx(kX1, kV) = std::cos(th);
    dfdx(kX1, kTheta) = -v * std::sin(th);
    dfdx(kY1, kV) = std::sin(th);
    dfdx(kY1, kTheta) = v * std::cos(th);
    dfdx(kTheta, kV) = t1 / p_.l1;
    dfdx(kPsi, kV) = t1 / p_.l1 - std::sin(x[kPsi]) / p_.l2;
    dfdx(kPsi, kPsi) = -v * std::cos(x[kPsi]) / p_.l2;
    dfdu.setZero();
    dfdu(kV, kAccel) = 1.0;
    dfdu(kTheta, kDelta1) = v * (1.0 + t1 * t1) / p_.l1;
    dfdu(kPsi, kDelta1) = v * (1.0 + t1 * t1) / p_.l1;
  }

  State state_max() const {
    const double inf = std::numeric_limits<double>::infinity();
    State m;
    m << inf, inf, p_.limits.v_max, inf, p_.limits.psi_max;
    return m;
  }
  /// |a| <= a_max, |δ1| <= δ1max.
  Input input_max() const { return Input(p_.limits.a_max, p_.limits.delta1_max); }
  /// |a| <= a_max, |tanδ1| <= tan δ1max.
  Input affine_input_max() const { return Input(p_.limits.a_max, std::tan(p_.limits.delta1_max)); }

  static constexpr const char* state_name(int i) {
    constexpr const char* names[kNx] = {"x1", "y1", "v", "theta", "psi"};
    return names[i];
  }
  static constexpr const char* input_name(int i) {
    constexpr const char* names[kNu] = {"accel", "delta1"};
    return names[i];
  }

  /// What an actuator is asked for (Msttr::setpoint()): the SSTTR's inputs are the acceleration and
  /// the steering angle themselves, held over the period.
  static constexpr bool kSetpointFromState = false;
  static Input setpoint(const State& /*x*/, const Input& u, double /*period*/) { return u; }
  static constexpr const char* setpoint_name(int i) {
    constexpr const char* names[kNu] = {"a", "delta1"};
    return names[i];
  }

 private:
  SsttrParams p_;
};

}  // namespace mcbf
