#pragma once
// Control barrier functions of any relative degree, differentiated generically.
//
// The Taylor series of the flow x(t) of ẋ = f(x) + G(x)·w is propagated about w = 0, with the
// kNu inputs seeded as the directions of a dual number. For any barrier h evaluated on that series
// (and on the time series t, for time-varying barriers such as moving obstacles), coefficient j of
// h(x(t), t) holds
//     value part:       h^(j)(0) / j!  with w = 0, i.e. (∂_t + L_f)^j h / j!
//     derivative part:  ∂/∂w of it,    zero for j < r (that is what relative degree r means),
//                                      and L_g (∂_t + L_f)^(r−1) h / r! at j = r.
// So one propagation per control step serves every barrier; a barrier costs only its own series
// arithmetic (two products for an obstacle disc). Nothing is derived by hand per model or barrier:
// any model with templated drift<S>/input_matrix<S> (and body_point<S> for point barriers) works.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "mcbf/ad/dual.hpp"
#include "mcbf/ad/taylor.hpp"
#include "mcbf/cbf/shape_barrier.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/obstacle.hpp"

namespace mcbf {

/// The series types of a model's flow truncated after t^R.
template <class Model, int R>
struct FlowSeries {
  static constexpr int kNx = Model::kNx;
  static constexpr int kNu = Model::kNu;
  static constexpr int kOrder = R;
  using Coefficient = Dual<kNu>;                ///< value + one derivative per input direction
  using Series = Taylor<Coefficient, R>;        ///< a function of time
  using State = Eigen::Matrix<Series, kNx, 1>;  ///< x(t)
};

namespace detail {
/// Pass K of propagate_flow: coefficient K+1 of x from f and G on the series truncated after t^K
/// (the higher coefficients are not needed yet, so the pass costs O(K²), not O(R²), per product).
/// G multiplies w = 0 + ε, so only the values of G's coefficients matter: G is evaluated on
/// value-only series, (kNu + 1) times cheaper than on dual ones.
template <int K, class Model, class StateSeries>
void flow_pass(const Model& model, StateSeries& xs) {
  constexpr int nx = Model::kNx, nu = Model::kNu;
  using Coefficient = Dual<nu>;
  Eigen::Matrix<Taylor<Coefficient, K>, nx, 1> xk;
  Eigen::Matrix<Taylor<double, K>, nx, 1> xv;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j <= K; ++j) {
      xk[i].c[j] = xs[i].c[j];
      xv[i].c[j] = xs[i].c[j].v;
    }
  const auto f = model.template drift<Taylor<Coefficient, K>>(xk);
  const auto g = model.template input_matrix<Taylor<double, K>>(xv);
  constexpr double inv = 1.0 / (K + 1);
  for (int i = 0; i < nx; ++i) {
    // ẋ_i = f_i + Σ_l G_il w_l with w_l = 0 + ε_l: the product with the seed only keeps G's value.
    Coefficient dk = f[i].c[K];
    for (int l = 0; l < nu; ++l) dk.d[l] += g(i, l).c[K];
    xs[i].c[K + 1] = dk * inv;
  }
}
template <class Model, class StateSeries, int... K>
void flow_passes(const Model& model, StateSeries& xs, std::integer_sequence<int, K...>) {
  (flow_pass<K>(model, xs), ...);
}
}  // namespace detail

/// Taylor series of x(t), x(0) = x, under ẋ = f(x) + G(x)·w linearised about w = 0 (w seeded as
/// the dual directions). Pass k makes coefficient k+1 exact from f, G evaluated on coefficients
/// 0..k: R evaluations of the model's templated drift and input matrix, no allocation.
template <int R, class Model>
void propagate_flow(const Model& model, const typename Model::State& x, typename FlowSeries<Model, R>::State& xs) {
  using FS = FlowSeries<Model, R>;
  using Series = typename FS::Series;
  for (int i = 0; i < FS::kNx; ++i) xs[i] = Series(x[i]);
  detail::flow_passes(model, xs, std::make_integer_sequence<int, R>{});
}

/// The time series t (for barriers that depend on time explicitly).
template <class Series>
Series time_series() {
  return Series::variable(typename Series::Scalar(0.0));
}

/// Obstacle disc barrier h = |p(t) − o(t)|² − (clearance + radius)² on a point's series p(t), with
/// the obstacle moving at its constant velocity, o(t) = o + v_o t: its motion enters every
/// derivative exactly. The obstacle's position is taken as its position now (t = 0).
template <class Series>
Series obstacle_barrier(const Point2<Series>& p, const Obstacle& o, double clearance) {
  Series dx = p.x;
  Series dy = p.y;
  dx.c[0] -= o.x;
  dy.c[0] -= o.y;
  if (Series::kOrder >= 1) {
    dx.c[1] -= o.vx;
    dy.c[1] -= o.vy;
  }
  const double d = clearance + o.radius;
  Series h = dx * dx + dy * dy;
  h.c[0] -= d * d;
  return h;
}

/// A point's series prepared once per step for all obstacles. With q(t) = p(t) − p(0) (q_0 = 0)
/// and e(t) = p(0) − o(t) (plain numbers, linear in t):
///     |p(t) − o(t)|² = |q|² + 2 q·e + |e|²,
/// so |q|² is shared by every obstacle and each obstacle costs only products of the dual series q
/// with the two-term series e: the same values as obstacle_barrier(), several times cheaper, and
/// no cancellation from large world coordinates (q and e are both relative quantities).
template <class Series>
struct PointSeries {
  using Coefficient = typename Series::Scalar;
  static constexpr int R = Series::kOrder;
  double x0 = 0.0, y0 = 0.0;  ///< p(0)
  Series qx, qy;              ///< p(t) − p(0)
  Series qq;                  ///< |q|²

  explicit PointSeries(const Point2<Series>& p) : x0(p.x.c[0].v), y0(p.y.c[0].v), qx(p.x), qy(p.y) {
    qx.c[0] = Coefficient(0.0);
    qy.c[0] = Coefficient(0.0);
    // p(0) may carry no input derivative (it is the current position); keep only its value.
    qq = qx * qx + qy * qy;
  }

  /// h = |p − o|² − (clearance + radius)² for an obstacle moving at its constant velocity.
  Series obstacle_barrier(const Obstacle& o, double clearance) const {
    const double e0x = x0 - o.x, e0y = y0 - o.y;  // e(t) = e0 − v_o t
    const double e1x = -o.vx, e1y = -o.vy;
    const double d = clearance + o.radius;
    Series h = qq;
    // 2 q·e: coefficient j is 2 (q_j e0 + q_(j−1) e1); q_0 = 0.
    for (int j = 1; j <= R; ++j) {
      Coefficient s = qx.c[j] * e0x + qy.c[j] * e0y;
      if (j >= 2) s += qx.c[j - 1] * e1x + qy.c[j - 1] * e1y;
      h.c[j] += s * 2.0;
    }
    // |e|² = |e0|² + 2 e0·e1 t + |e1|² t².
    h.c[0] += e0x * e0x + e0y * e0y - d * d;
    if (R >= 1) h.c[1] += 2.0 * (e0x * e1x + e0y * e1y);
    if (R >= 2) h.c[2] += e1x * e1x + e1y * e1y;
    return h;
  }

  /// h = φ(S) (shape_barrier.hpp), D = clearance + radius, for an obstacle of any shape with its
  /// support planes: S is the smooth lower bound of the distance to its core, so h >= 0 keeps the point
  /// at least D from the core, and h reads like the disc barrier |p − o|² − D² (the same gains).
  Series shape_barrier(const Obstacle& o, const SupportPlanes& planes, double clearance) const {
    Series px = qx, py = qy;
    px.c[0] = Coefficient(x0);
    py.c[0] = Coefficient(y0);
    return shape_barrier_of_distance(smooth_core_distance_series(o, planes, px, py), clearance + o.radius);
  }
};

/// One-sided state limit: upper side h = limit − x_i >= 0, lower side h = x_i + limit >= 0.
template <class Series>
Series state_limit_barrier(const Series& xi, double limit, bool upper) {
  return upper ? limit - xi : xi + limit;
}

/// Lowest order j <= R at which an input appears in the series (|∂c_j/∂w| > tol·scale), or −1
/// when none does up to R. scale: a magnitude for the relative threshold (≥ 1).
template <class Series>
int input_order(const Series& h, double tol = 1e-10) {
  double scale = 1.0;
  for (int j = 0; j <= Series::kOrder; ++j) scale = std::max(scale, h.c[j].max_abs_derivative());
  for (int j = 0; j <= Series::kOrder; ++j)
    if (h.c[j].max_abs_derivative() > tol * scale) return j;
  return -1;
}

/// The drift derivatives and input row of one barrier of relative degree r, from its series.
template <int Nu, int R>
struct BarrierDerivatives {
  int degree = 0;                      ///< r
  double h[R + 1] = {};                ///< h^(j) with w = 0, j = 0..r (h^(r) = L_f^r h)
  Eigen::Matrix<double, 1, Nu> lg_lf;  ///< L_g L_f^(r−1) h: ∂h^(r)/∂w
  double leak = 0.0;                   ///< largest |∂h^(j)/∂w| for j < r (0 when r is right)

  /// h^(r) for the input w: L_f^r h + L_g L_f^(r−1) h · w.
  double highest(const Eigen::Matrix<double, Nu, 1>& w) const { return h[degree] + lg_lf.dot(w); }
};

/// Reads the derivatives of a barrier of declared degree r (1 <= r <= R) off its series.
template <int R, class Series>
BarrierDerivatives<Series::Scalar::kDirections, R> barrier_derivatives(const Series& hs, int r) {
  constexpr int Nu = Series::Scalar::kDirections;
  static_assert(Series::kOrder >= R, "the series is too short for the requested order");
  BarrierDerivatives<Nu, R> out;
  out.degree = r;
  double factorial = 1.0;
  for (int j = 0; j <= r; ++j) {
    if (j > 0) factorial *= j;
    out.h[j] = hs.c[j].v * factorial;
    if (j < r) out.leak = std::max(out.leak, hs.c[j].max_abs_derivative() * factorial);
  }
  for (int l = 0; l < Nu; ++l) out.lg_lf[l] = hs.c[r].d[l] * factorial;
  return out;
}

/// Generic entry point: the series of any barrier h(x, t) along the flow, for a barrier written as
/// a generic callable `h(const FlowSeries::State& xs, const Series& t) -> Series` (it may call the
/// model's templated functions). Adding a barrier needs no derivation: write h, this differentiates.
template <int R, class Model, class H>
typename FlowSeries<Model, R>::Series barrier_series(const Model& model, const typename Model::State& x, H&& h) {
  typename FlowSeries<Model, R>::State xs;
  propagate_flow<R>(model, x, xs);
  return h(xs, time_series<typename FlowSeries<Model, R>::Series>());
}

/// The generic relative degree of a barrier family h(xs, obstacle): the lowest order at which an
/// input appears, over pseudo-random states within the model's limits and random obstacles (a state
/// where it is higher is a loss of authority, reported per step). 0: the input enters h itself;
/// −1: no input up to order R.
template <int R, class Model, class H>
int probe_relative_degree(const Model& model, H&& h) {
  using State = typename Model::State;
  const State smax = model.state_max();
  std::uint64_t seed = 0x9E3779B97F4A7C15ull;
  auto uniform = [&](double lo, double hi) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * (static_cast<double>(seed >> 11) * (1.0 / 9007199254740992.0));
  };
  int best = -1;
  for (int trial = 0; trial < 8; ++trial) {
    State x;
    for (int i = 0; i < Model::kNx; ++i) {
      const double m = std::isfinite(smax[i]) ? 0.9 * smax[i] : 5.0;
      x[i] = uniform(-m, m);
    }
    const Obstacle o{uniform(-20, 20), uniform(-20, 20), uniform(0.5, 2.0), uniform(-1, 1), uniform(-1, 1)};
    typename FlowSeries<Model, R>::State xs;
    propagate_flow<R>(model, x, xs);
    const int j = input_order(h(xs, o));
    if (j > 0 && (best < 0 || j < best)) best = j;
    if (j == 0) best = 0;
  }
  return best;
}

/// The relative degree of the obstacle barriers of a point `offset` ahead of `body`'s reference point.
template <int R, class Model>
int point_relative_degree(const Model& model, Body body, double offset) {
  using Series = typename FlowSeries<Model, R>::Series;
  return probe_relative_degree<R>(model, [&](const typename FlowSeries<Model, R>::State& xs, const Obstacle& o) {
    return obstacle_barrier(model.template body_point<Series>(xs, body, offset), o, 1.0);
  });
}

/// Whether the longitudinal input (Model::kLongitudinalInput: jerk, acceleration) appears in the
/// order-r coefficient of the point's obstacle barrier at generic states: if not, the barrier's row
/// can steer but not brake.
template <int R, class Model>
bool point_barrier_can_brake(const Model& model, Body body, double offset, int r) {
  using Series = typename FlowSeries<Model, R>::Series;
  int found = 0;
  probe_relative_degree<R>(model, [&](const typename FlowSeries<Model, R>::State& xs, const Obstacle& o) {
    const Series h = obstacle_barrier(model.template body_point<Series>(xs, body, offset), o, 1.0);
    double scale = 1.0;
    for (int j = 0; j <= R; ++j) scale = std::max(scale, h.c[j].max_abs_derivative());
    if (std::abs(h.c[r].d[Model::kLongitudinalInput]) > 1e-10 * scale) ++found;
    return h;
  });
  return found > 0;
}

/// γ v(t)² on the flow series: the speed term of a point barrier h − γ v² (config.hpp).
template <class Model, class StateSeries>
auto speed_term(const StateSeries& xs, double gamma) {
  return (xs[Model::kV] * xs[Model::kV]) * gamma;
}

}  // namespace mcbf
