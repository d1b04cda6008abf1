#pragma once
// A smooth distance to a shape (model/obstacle.hpp) that is never larger than the true one: what an
// obstacle barrier of any relative degree needs where the Euclidean distance to a polygon is only
// C¹ (its second derivative jumps where the nearest point passes from an edge to a vertex).
//
// Construction. For a unit direction d, σ(d) = max over the core's vertices of d·v is the core's
// support value, and every point q of the core has d·q <= σ(d); so for any point p and any direction,
//     s_d(p) = d·p − σ(d) <= |p − q*| = dist(p, core)        (q* the nearest point of the core).
// The planes used: each edge's outward normal and, at each vertex, its normal cone (between the
// normals of its two edges; a segment's ends and a point have half and whole turns) cut into pieces
// of at most kSupportStep. Their max is exact on the faces, and outside the core it is at least
// cos(kSupportStep / 2) × the distance: the nearest point's normal lies in some cone, within half a
// piece of one of its planes, and that plane supports the core at the nearest point.
// The max is smoothed by log-sum-exp, which exceeds it by at most log(K)/β for K planes, so
//     S(p) = (1/β) log Σ_k exp(β s_k(p)) − log(K)/β  <=  max_k s_k(p)  <=  dist(p, core),
// C^∞ everywhere, and below the distance by at most (1 − cos(kSupportStep/2))·dist + log(K)/β.
// Its curvature across the seam of two neighbouring planes is at most β·sin²(kSupportStep/2): the
// fine cut keeps it near that of the rounded distance itself.
//
// The barrier of a vehicle point with clearance ρ against a shape grown by r, D = ρ + r:
//     h = φ(S) = κ (S − D) (√(S² + ε²) + D),   ε = D / 2,   κ = 2 / (√(5/4) + 1),
// the disc barrier's |p − o|² − D² = (d − D)(d + D) with its second factor made smooth and positive
// where S <= 0 (inside the core, where d + D would turn the sign). So h has the sign of S − D
// everywhere and grows with S (dφ/dS > 0); its slope at the boundary is 2D, the disc barrier's, and far
// away it is κ S², as the disc's is d²: the same gains and the same speed term γ v² read the same way
// (h >= γ v² keeps S >= √(D² + γ v² / κ) at most, as the disc's keeps d >= √(D² + γ v²)). φ(S) is
// below φ(true distance) wherever S is below the distance, so the barrier inherits S's conservatism.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "mcbf/ad/taylor.hpp"
#include "mcbf/model/geometry.hpp"

namespace mcbf {

/// The largest angle between neighbouring support planes [rad] (11.25°).
constexpr double kSupportStep = M_PI / 16.0;
/// The smoothing of the planes' max [1/m]: log(K)/β is at most 0.062 m for K = 42.
constexpr double kSupportSharpness = 60.0;
/// Planes of a shape: its edges' normals and the cuts of its vertices' cones (a full turn in all).
constexpr int kMaxSupportPlanes = kMaxShapeVertices + 32 + 2;
/// Planes lower than the highest by more than this [m] are left out of a series: their share of the
/// sum is below exp(−β × this) × K < 1e-9 m, and leaving terms out only lowers S (still conservative).
constexpr double kSupportCutoff = 0.45;

/// The support planes of a shape's core, in the shape's frame: unit normals and support values.
struct SupportPlanes {
  int count = 0;
  std::array<Point2<double>, kMaxSupportPlanes> normal{};
  std::array<double, kMaxSupportPlanes> offset{};

  SupportPlanes() = default;
  explicit SupportPlanes(const Obstacle& shape) {
    const int n = shape.num_vertices;
    const auto& v = shape.vertices;
    // The cone at vertex i spans from angle `from` counter-clockwise by `span`; each cut direction
    // is supported at that vertex. Edge normals open each cone (and close the previous one).
    auto cone = [&](const Point2<double>& at, double from, double span, bool include_first) {
      const int pieces = std::max(1, static_cast<int>(std::ceil(span / kSupportStep - 1e-12)));
      for (int j = include_first ? 0 : 1; j < pieces; ++j) {
        const double a = from + span * j / pieces;
        add({std::cos(a), std::sin(a)}, at);
      }
    };
    if (n == 1) {
      cone(v[0], 0.0, 2.0 * M_PI, true);
      return;
    }
    if (n == 2) {
      const double a = std::atan2(v[1].y - v[0].y, v[1].x - v[0].x);  // along the segment
      // The right side's normal (a − π/2), the cap at v[1] turning to the left side's (a + π/2),
      // the left side's, and the cap at v[0] back to the right side's.
      cone(v[1], a - M_PI / 2, M_PI, true);
      cone(v[0], a + M_PI / 2, M_PI, true);
      return;
    }
    for (int i = 0; i < n; ++i) {
      const Point2<double>& a = v[i];
      const Point2<double>& b = v[(i + 1) % n];
      const Point2<double>& c = v[(i + 2) % n];
      const double out_ab = std::atan2(b.y - a.y, b.x - a.x) - M_PI / 2;  // outward normal of a→b
      const double out_bc = std::atan2(c.y - b.y, c.x - b.x) - M_PI / 2;
      double span = out_bc - out_ab;  // the exterior angle at b, in (0, π)
      while (span < 0.0) span += 2.0 * M_PI;
      while (span >= 2.0 * M_PI) span -= 2.0 * M_PI;
      cone(b, out_ab, span, true);  // the edge a→b's normal, then the cuts of b's cone
    }
  }

  /// Adds a plane of unit normal d supported at the vertex `at`.
  void add(const Point2<double>& d, const Point2<double>& at) {
    normal[count] = d;
    offset[count] = d.x * at.x + d.y * at.y;
    ++count;
  }

  /// The planes' values at p (in the shape's frame): s_k = d_k·p − σ_k.
  double value(int k, const Point2<double>& p) const { return normal[k].x * p.x + normal[k].y * p.y - offset[k]; }
};

/// S(p): the smooth lower bound of the distance from p (world) to the shape's core, `dt` seconds
/// after it was observed. Subtract the shape's radius for the distance to the shape itself.
inline double smooth_core_distance(const Obstacle& shape, const SupportPlanes& planes, const Point2<double>& p,
                                   double dt = 0.0) {
  const Point2<double> local = shape.to_local(p, dt);
  double top = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < planes.count; ++k) top = std::max(top, planes.value(k, local));
  double sum = 0.0;
  for (int k = 0; k < planes.count; ++k) sum += std::exp(kSupportSharpness * (planes.value(k, local) - top));
  return top + (std::log(sum) - std::log(static_cast<double>(planes.count))) / kSupportSharpness;
}

/// S along a point's Taylor series p(t) (world; coefficients of any scalar type with a value
/// member `.v`, e.g. Dual), against the shape moving and turning at its constant rates: the series
/// of S(p(t), t). Only the planes within kSupportCutoff of the highest at t = 0 are expanded.
template <class Series>
Series smooth_core_distance_series(const Obstacle& shape, const SupportPlanes& planes, const Series& px,
                                   const Series& py) {
  constexpr int R = Series::kOrder;
  // The shape's frame along t: its heading ψ0 + ω t (cos and sin as plain series) and its position.
  using Plain = Taylor<double, R>;
  Plain psi(shape.heading);
  if (R >= 1) psi.c[1] = shape.yaw_rate;
  Plain sn, cs;
  sincos(psi, sn, cs);
  // p − c(t) in world axes, then rotated into the shape's frame: local = Rᵀ(ψ) (p − c).
  Series dx = px, dy = py;
  dx.c[0] -= shape.x;
  dy.c[0] -= shape.y;
  if (R >= 1) {
    dx.c[1] -= shape.vx;
    dy.c[1] -= shape.vy;
  }
  auto times = [](const Plain& a, const Series& b) {  // a plain series times a series
    Series r;                                         // zero
    for (int k = 0; k <= R; ++k)
      for (int i = 0; i <= k; ++i) r.c[k] += b.c[k - i] * a.c[i];
    return r;
  };
  const bool turning = shape.yaw_rate != 0.0;
  const double c0 = std::cos(shape.heading), s0 = std::sin(shape.heading);
  const Series lx = turning ? times(cs, dx) + times(sn, dy) : dx * c0 + dy * s0;
  const Series ly = turning ? times(cs, dy) - times(sn, dx) : dy * c0 - dx * s0;
  const Point2<double> local0{lx.c[0].v, ly.c[0].v};
  double top = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < planes.count; ++k) top = std::max(top, planes.value(k, local0));
  Series sum;  // zero
  for (int k = 0; k < planes.count; ++k) {
    if (planes.value(k, local0) < top - kSupportCutoff) continue;
    Series sk = lx * planes.normal[k].x + ly * planes.normal[k].y;
    sk.c[0] -= planes.offset[k] + top;
    sum += exp(sk * kSupportSharpness);
  }
  Series out = log(sum) * (1.0 / kSupportSharpness);
  out.c[0] += top - std::log(static_cast<double>(planes.count)) / kSupportSharpness;
  return out;
}

/// The softening of the barrier's second factor, ε / D.
constexpr double kShapeBarrierSoftening = 0.5;

/// φ(S) of the header: the shape barrier for a (smooth lower bound of the) distance S to the core and
/// the distance D = ρ + r to keep; any scalar or series type with sqrt.
template <class T>
T shape_barrier_of_distance(const T& s, double d) {
  using std::sqrt;
  const double eps = kShapeBarrierSoftening * d;
  const double kappa = 2.0 / (std::sqrt(1.0 + kShapeBarrierSoftening * kShapeBarrierSoftening) + 1.0);
  return (s - d) * (sqrt(s * s + eps * eps) + d) * kappa;
}

/// The largest distance S at which φ(S) = γ v² can hold (the safety distance at speed v of a barrier
/// h − γ v²): φ(S) >= κ (S² − D²) for S >= D, so √(D² + γ v² / κ) bounds it from above.
inline double shape_safety_distance(double d, double gamma_v2) {
  const double kappa = 2.0 / (std::sqrt(1.0 + kShapeBarrierSoftening * kShapeBarrierSoftening) + 1.0);
  return std::sqrt(d * d + gamma_v2 / kappa);
}

/// A distance d to the core beyond which S >= D holds at every point (S >= cos(kSupportStep/2) d
/// − log(K)/β, K <= kMaxSupportPlanes): what the backup check keeps, so that it verifies the barrier's
/// own set: 0.5 % + 6.3 cm above D. (The top plane is in every series, so a series keeps the bound.)
inline double distance_keeping_smooth_bound(double d) {
  return (d + std::log(static_cast<double>(kMaxSupportPlanes)) / kSupportSharpness) / std::cos(kSupportStep / 2);
}

}  // namespace mcbf
