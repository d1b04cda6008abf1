#pragma once
// Multi-steering tractor-trailer (MSTTR), paper eq. (23)-(24).
//   state x = [x1, y1, v, a, θ, ψ, δ1, δ2], input u = [J, ω1, ω2]
//   ẋ1 = v cosθ, ẏ1 = v sinθ, v̇ = a, ȧ = J, θ̇ = v/l1 tanδ1,
//   ψ̇ = v/l1 tanδ1 − v/l2 (tanδ2 cosψ + sinψ), δ̇1 = ω1, δ̇2 = ω2.
// ψ is the tractor heading minus the trailer heading; the trailer's reference point is
// p2 = p1 − l2 [cos(θ−ψ), sin(θ−ψ)].

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mcbf/model/body.hpp"

namespace mcbf {

/// Magnitude limits of Table 1 (MSTTR column). All must be > 0.
struct MsttrLimits {
  double v_max = 20.0;        ///< m/s, |v|
  double a_max = 1.0;         ///< m/s², |a|
  double psi_max = 0.784;     ///< rad, |ψ| (articulation, against jackknifing)
  double delta1_max = 0.784;  ///< rad, |δ1|
  double delta2_max = 0.784;  ///< rad, |δ2|
  double jerk_max = 2.5;      ///< m/s³, |J|
  double omega1_max = 1.5;    ///< rad/s, |ω1|
  double omega2_max = 0.5;    ///< rad/s, |ω2|
};

/// Geometry and limits of an MSTTR. Defaults are the paper's.
struct MsttrParams {
  double l1 = 2.5;  ///< tractor wheelbase [m]
  double l2 = 5.5;  ///< hitch to trailer axle [m]
  MsttrLimits limits{};
  Footprint tractor = default_tractor_footprint();
  Footprint trailer = default_trailer_footprint();
};

/// The MSTTR's sizes and the names of its state and input indices.
struct MsttrLayout : StateSpace<8, 3> {
  enum StateIndex : int { kX1 = 0, kY1, kV, kA, kTheta, kPsi, kDelta1, kDelta2 };
  enum InputIndex : int { kJerk = 0, kOmega1, kOmega2 };
  /// The input that brakes (for barriers that need braking authority).
  static constexpr int kLongitudinalInput = kJerk;
};

/// The MSTTR in input-affine form ẋ = f(x) + G(x) u. Its affine input is its physical input.
class Msttr : public MsttrLayout, public TractorTrailerBodies<Msttr, MsttrLayout> {
 public:
  static constexpr const char* kName = "msttr";

  /// Throws std::invalid_argument naming the parameter when one is not finite and positive.
  explicit Msttr(const MsttrParams& params = {}) : p_(params) { validate(p_); }

  const MsttrParams& params() const { return p_; }

  static void validate(const MsttrParams& p) {
    const auto positive = [](const char* key, double value) { require_positive("msttr", key, value); };
    positive("l1", p.l1);
    positive("l2", p.l2);
    const MsttrLimits& l = p.limits;
    positive("limits.v_max", l.v_max);
    positive("limits.a_max", l.a_max);
    positive("limits.psi_max", l.psi_max);
    positive("limits.delta1_max", l.delta1_max);
    positive("limits.delta2_max", l.delta2_max);
    positive("limits.jerk_max", l.jerk_max);
    positive("limits.omega1_max", l.omega1_max);
    positive("limits.omega2_max", l.omega2_max);
    if (l.delta1_max >= M_PI / 2 || l.delta2_max >= M_PI / 2 || l.psi_max >= M_PI / 2)
      throw std::invalid_argument("msttr.limits: steering and articulation limits must be < pi/2 rad");
    p.tractor.validate("msttr.tractor");
    p.trailer.validate("msttr.trailer");
  }

  /// Drift f(x).
  template <class S>
  StateT<S> drift(const StateT<S>& x) const {
    using std::tan;
    return drift_with(x, tan(x[kDelta1]), tan(x[kDelta2]));
  }

  /// What the dynamics take from the steering alone: tan δ1, tan δ2.
  struct Steering {
    double tan_d1 = 0.0, tan_d2 = 0.0;
  };
  /// The input leaves the steering where it is (ω1 = ω2 = 0): along a trajectory under it the steering
  /// states do not change, bit for bit, so Steering taken once holds at every RK4 stage.
  static bool holds_steering(const Input& u) { return u[kOmega1] == 0.0 && u[kOmega2] == 0.0; }
  Steering steering(const State& x, const Input& /*u*/) const { return {std::tan(x[kDelta1]), std::tan(x[kDelta2])}; }
  /// dynamics(x, u) with the steering's factors given: the same, bit for bit, where s = steering(x, u).
  State dynamics(const State& x, const Input& u, const Steering& s) const {
    State dx = drift_with(x, s.tan_d1, s.tan_d2);
    dx[kA] += u[kJerk];
    dx[kDelta1] += u[kOmega1];
    dx[kDelta2] += u[kOmega2];
    return dx;
  }

  /// Input matrix G(x) (constant for the MSTTR).
  template <class S>
  InputMatrixT<S> input_matrix(const StateT<S>& /*x*/) const {
    InputMatrixT<S> g;
    for (int i = 0; i < kNx; ++i)
      for (int j = 0; j < kNu; ++j) g(i, j) = S(0.0);
    g(kA, kJerk) = S(1.0);
    g(kDelta1, kOmega1) = S(1.0);
    g(kDelta2, kOmega2) = S(1.0);
    return g;
  }

  /// F(x, u) = f(x) + G(x) u with the physical input u.
  template <class S>
  StateT<S> dynamics(const StateT<S>& x, const InputT<S>& u) const {
    StateT<S> dx = drift(x);
    dx[kA] += u[kJerk];
    dx[kDelta1] += u[kOmega1];
    dx[kDelta2] += u[kOmega2];
    return dx;
  }

  /// The input of the affine form, w = φ(u); identity for the MSTTR.
  Input affine_input(const Input& u) const { return u; }
  /// The physical input u = φ⁻¹(w); identity for the MSTTR.
  Input physical_input(const Input& w) const { return w; }

  /// Analytic Jacobians ∂F/∂x and ∂F/∂u at (x, u).
  void jacobians(const State& x, const Input& /*u*/, StateMatrix& dfdx, InputMatrix& dfdu) const {
    const double v = x[kV], th = x[kTheta], psi = x[kPsi];
    const double t1 = std::tan(x[kDelta1]), t2 = std::tan(x[kDelta2]);
    const double c_psi = std::cos(psi), s_psi = std::sin(psi);
    dfdx.setZero();
    dfdx(kX1, kV) = std::cos(th);
    dfdx(kX1, kTheta) = -v * std::sin(th);
    dfdx(kY1, kV) = std::sin(th);
    dfdx(kY1, kTheta) = v * std::cos(th);
    dfdx(kV, kA) = 1.0;
    dfdx(kTheta, kV) = t1 / p_.l1;
    dfdx(kTheta, kDelta1) = v * (1.0 + t1 * t1) / p_.l1;
    dfdx(kPsi, kV) = t1 / p_.l1 - (t2 * c_psi + s_psi) / p_.l2;
    dfdx(kPsi, kPsi) = -v * (-t2 * s_psi + c_psi) / p_.l2;
    dfdx(kPsi, kDelta1) = v * (1.0 + t1 * t1) / p_.l1;
    dfdx(kPsi, kDelta2) = -v * (1.0 + t2 * t2) * c_psi / p_.l2;
    dfdu = input_matrix<double>(x);
  }

  /// Symmetric bounds: |x_i| <= state_max()[i] (infinity where unconstrained), eq. (40).
  State state_max() const {
    const double inf = std::numeric_limits<double>::infinity();
    const MsttrLimits& l = p_.limits;
    State m;
    m << inf, inf, l.v_max, l.a_max, inf, l.psi_max, l.delta1_max, l.delta2_max;
    return m;
  }
  /// Symmetric bounds |u_i| <= input_max()[i], eq. (41).
  Input input_max() const {
    const MsttrLimits& l = p_.limits;
    return Input(l.jerk_max, l.omega1_max, l.omega2_max);
  }
  /// Bounds of the affine input w (the same as u for the MSTTR).
  Input affine_input_max() const { return input_max(); }

  static constexpr const char* state_name(int i) {
    constexpr const char* names[kNx] = {"x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"};
    return names[i];
  }
  static constexpr const char* input_name(int i) {
    constexpr const char* names[kNu] = {"jerk", "omega1", "omega2"};
    return names[i];
  }

  /// What an actuator is asked for: the acceleration and the steering angles that the input u, held
  /// from state x for `period` seconds, leads to. a, δ1 and δ2 are integrators of J, ω1 and ω2, so
  /// these are exactly the model's states at the period's end (a vehicle that takes set-points
  /// rather than rates tracks these).
  static constexpr bool kSetpointFromState = true;  ///< setpoint() needs the state (else it is unknown)
  static Input setpoint(const State& x, const Input& u, double period) {
    return Input(x[kA] + u[kJerk] * period, x[kDelta1] + u[kOmega1] * period, x[kDelta2] + u[kOmega2] * period);
  }
  static constexpr const char* setpoint_name(int i) {
    constexpr const char* names[kNu] = {"a", "delta1", "delta2"};
    return names[i];
  }

 private:
  template <class S>
  StateT<S> drift_with(const StateT<S>& x, const S& tan_d1, const S& tan_d2) const {
    using std::cos;
    using std::sin;
    const S& v = x[kV];
    const S yaw_rate = v * tan_d1 / p_.l1;
    StateT<S> f;
    f[kX1] = v * cos(x[kTheta]);
    f[kY1] = v * sin(x[kTheta]);
    f[kV] = x[kA];
    f[kA] = S(0.0);
    f[kTheta] = yaw_rate;
    f[kPsi] = yaw_rate - v * (tan_d2 * cos(x[kPsi]) + sin(x[kPsi])) / p_.l2;
    f[kDelta1] = S(0.0);
    f[kDelta2] = S(0.0);
    return f;
  }

  MsttrParams p_;
};

}  // namespace mcbf
