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
#include <cmath>

#include "mcbf/body.hpp"
#include "mcbf/dual.hpp"
#include "mcbf/obstacle.hpp"
#include "mcbf/taylor.hpp"

namespace mcbf {

/// The series types of a model's flow truncated after t^R.
template <class Model, int R>
struct FlowSeries {
  static constexpr int kNx = Model::kNx;
  static constexpr int kNu = Model::kNu;
  static constexpr int kOrder = R;
  using Coefficient = Dual<kNu>;               ///< value + one derivative per input direction
  using Series = Taylor<Coefficient, R>;       ///< a function of time
  using State = Eigen::Matrix<Series, kNx, 1>;  ///< x(t)
};

/// Taylor series of x(t), x(0) = x, under ẋ = f(x) + G(x)·w linearised about w = 0 (w seeded as
/// the dual directions). Pass k makes coefficient k+1 exact from f, G evaluated on coefficients
/// 0..k: R evaluations of the model's templated drift and input matrix, no allocation.
template <int R, class Model>
void propagate_flow(const Model& model, const typename Model::State& x, typename FlowSeries<Model, R>::State& xs) {
  using FS = FlowSeries<Model, R>;
  using Series = typename FS::Series;
  for (int i = 0; i < FS::kNx; ++i) xs[i] = Series(x[i]);
  for (int k = 0; k < R; ++k) {
    const auto f = model.template drift<Series>(xs);
    const auto g = model.template input_matrix<Series>(xs);
    const double inv = 1.0 / (k + 1);
    for (int i = 0; i < FS::kNx; ++i) {
      // ẋ_i = f_i + Σ_l G_il w_l with w_l = 0 + ε_l: the product with the seed only keeps G's value.
      typename FS::Coefficient dk = f[i].c[k];
      for (int l = 0; l < FS::kNu; ++l) dk.d[l] += g(i, l).c[k].v;
      xs[i].c[k + 1] = dk * inv;
    }
  }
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
  for (int j = 0; j <= Series::kOrder; ++j) scale = std::fmax(scale, h.c[j].max_abs_derivative());
  for (int j = 0; j <= Series::kOrder; ++j)
    if (h.c[j].max_abs_derivative() > tol * scale) return j;
  return -1;
}

/// The drift derivatives and input row of one barrier of relative degree r, from its series.
template <int Nu, int R>
struct BarrierDerivatives {
  int degree = 0;                           ///< r
  double h[R + 1] = {};                     ///< h^(j) with w = 0, j = 0..r (h^(r) = L_f^r h)
  Eigen::Matrix<double, 1, Nu> lg_lf;       ///< L_g L_f^(r−1) h: ∂h^(r)/∂w
  double leak = 0.0;                        ///< largest |∂h^(j)/∂w| for j < r (0 when r is right)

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
    if (j < r) out.leak = std::fmax(out.leak, hs.c[j].max_abs_derivative() * factorial);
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

}  // namespace mcbf
