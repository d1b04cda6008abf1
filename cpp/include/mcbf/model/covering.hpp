#pragma once
// Covering a body's rectangular footprint by discs centred on its axis, and the exact proof that a
// set of such discs covers it.
//
// A barrier h = |p − o|² − (ρ + r)² >= 0 keeps the obstacle disc (radius r) outside the disc of
// radius ρ about the body point p. The body is safe when its box lies inside the union of its
// points' ρ-discs: then no part of the box can touch an obstacle while every barrier holds.
//
// Proof of coverage (exact, no sampling). Put the box in the body frame: x along the axis in
// [−behind, ahead], y across in [−w, w] with w = width/2. A disc centred at (c, 0) with radius ρ
// contains the point (x, y) iff (x − c)² + y² <= ρ². For |y| <= w this holds whenever it holds at
// y = w, so the box is covered iff its two long edges are, and the edge y = w meets the disc in the
// interval |x − c| <= s, s = sqrt(ρ² − w²) (empty when ρ < w). The box is covered iff these
// intervals cover [−behind, ahead]: uncovered_point() sweeps them and returns the first point of
// the edge that none contains, or nothing.
//
// The covering of n equal discs: slices of length L/n, each disc at its slice's middle, radius
// sqrt((L/2n)² + w²): each slice's four corners lie on its disc, so the intervals meet end to end.
// The radius is rounded up by kCoveringRoundUp so that the proof holds in floating point too.
//
// Configuration-time code: it allocates and throws std::invalid_argument naming the key.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/model/body.hpp"

namespace mcbf {

/// Added to every computed covering radius [m] so that rounding never opens a gap between discs.
constexpr double kCoveringRoundUp = 1e-9;

/// The footprint covering's defaults: the fewest equal discs whose radius is within 15 % of half the
/// box's width, each barrier's clearance ρ = that radius + 0.2 m (room for the sampled-data step).
constexpr double kDefaultCoveringTolerance = 0.15;
constexpr double kDefaultCoveringMargin = 0.2;

/// The safety filter's capacity of barrier points, both bodies together; one body's covering may use
/// all of them.
constexpr int kMaxBarrierPoints = 16;
constexpr int kMaxCoveringDiscs = kMaxBarrierPoints;

/// The footprint grown by `margin` on every side.
inline Footprint grown_footprint(const Footprint& f, double margin) {
  return Footprint{f.ahead + margin, f.behind + margin, f.width + 2.0 * margin};
}

/// The smallest box about the body's reference point that holds both (each reaches as far as the
/// farther of the two, ahead, behind and across).
inline Footprint enclosing_footprint(const Footprint& a, const Footprint& b) {
  return Footprint{std::max(a.ahead, b.ahead), std::max(a.behind, b.behind), std::max(a.width, b.width)};
}

/// "(3.5 m ahead, 1 m behind, 2 m wide)": a box in a message.
inline std::string footprint_text(const Footprint& f) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g m ahead, %.6g m behind, %.6g m wide)", f.ahead, f.behind, f.width);
  return buf;
}

/// The radius of the smallest disc about the body's reference point that contains its box (the
/// farthest corner), rounded up as every covering radius is.
inline double reference_disc_radius(const Footprint& f) {
  return std::hypot(std::max(f.ahead, f.behind), 0.5 * f.width) + kCoveringRoundUp;
}

/// A disc on a body's axis: its centre `offset` metres ahead of the body's reference point.
struct AxisDisc {
  double offset = 0.0;  ///< [m]
  double radius = 0.0;  ///< [m]
};

/// The radius of n equal discs covering the footprint exactly (before kCoveringRoundUp).
inline double covering_radius(const Footprint& f, int n) {
  const double length = f.ahead + f.behind;
  return std::hypot(length / (2.0 * n), 0.5 * f.width);
}

/// The smallest n whose covering radius is at most (1 + tolerance) × half the width, at most
/// `max_discs`. Throws naming `where` when even max_discs discs are not that tight.
inline int covering_disc_count(const Footprint& f, double tolerance, int max_discs, const std::string& where) {
  const double target = (1.0 + tolerance) * 0.5 * f.width;
  for (int n = 1; n <= max_discs; ++n)
    if (covering_radius(f, n) <= target) return n;
  throw std::invalid_argument(where + ": a " + std::to_string(f.ahead + f.behind) + " m × " + std::to_string(f.width) +
                              " m box needs more than " + std::to_string(max_discs) +
                              " discs for a radius within (1 + tolerance) × half its width; raise the tolerance or "
                              "give the number of discs");
}

/// n equal discs covering the footprint, rear to front.
inline std::vector<AxisDisc> footprint_covering(const Footprint& f, int n) {
  const double length = f.ahead + f.behind;
  const double radius = covering_radius(f, n) + kCoveringRoundUp;
  std::vector<AxisDisc> discs(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) discs[i] = AxisDisc{-f.behind + (i + 0.5) * length / n, radius};
  return discs;
}

/// A body's barrier discs of the footprint covering: `discs` equal discs (0: the fewest within
/// `tolerance`, covering_disc_count), each radius grown by `margin` (the barrier's clearance ρ).
/// Throws std::invalid_argument naming `where` when the box needs more than kMaxCoveringDiscs.
inline std::vector<AxisDisc> covering_discs(const Footprint& f, int discs, double tolerance, double margin,
                                            const std::string& where) {
  const int n = discs > 0 ? discs : covering_disc_count(f, tolerance, kMaxCoveringDiscs, where);
  std::vector<AxisDisc> out = footprint_covering(f, n);
  for (AxisDisc& d : out) d.radius += margin;
  return out;
}

/// The discs of `body`'s points among `points` (anything with body, offset and clearance), as
/// (offset, radius = clearance): what the proof below checks.
template <class Points>
std::vector<AxisDisc> body_discs(const Points& points, Body body) {
  std::vector<AxisDisc> discs;
  for (const auto& p : points)
    if (p.body == body) discs.push_back({p.offset, p.clearance});
  return discs;
}

/// A point of the footprint's boundary outside every disc (body frame: along the axis from the
/// reference point, across to the left), and how to name it.
struct UncoveredPoint {
  double along = 0.0;
  double across = 0.0;
  std::string where;  ///< "the front-left corner", "the left and right edges 2.300 m ahead of the axle", ...
};

/// Empty when the discs' union contains the footprint (exact: see the top of this file), else the
/// first boundary point from the rear that no disc contains.
inline std::optional<UncoveredPoint> uncovered_point(const Footprint& f, const std::vector<AxisDisc>& discs) {
  const double w = 0.5 * f.width;
  struct Interval {
    double lo, hi;
  };
  std::vector<Interval> intervals;
  for (const AxisDisc& d : discs) {
    const double excess = d.radius * d.radius - w * w;
    if (excess < 0.0) continue;  // narrower than the box: it contains no point of either long edge
    const double s = std::sqrt(excess);
    intervals.push_back({d.offset - s, d.offset + s});
  }
  std::sort(intervals.begin(), intervals.end(), [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
  // The edge point the sweep reports for an uncovered stretch (lo, hi) of [−behind, ahead]: a corner
  // when the stretch reaches one, else its middle, so the point is outside every disc.
  auto gap = [&](double lo, double hi) {
    auto text = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3f", v);
      return std::string(buf);
    };
    if (lo < -f.behind)
      return UncoveredPoint{-f.behind, w, "the rear-left corner (" + text(-f.behind) + ", " + text(w) + ")"};
    if (hi >= f.ahead)
      return UncoveredPoint{f.ahead, w, "the front-left corner (" + text(f.ahead) + ", " + text(w) + ")"};
    const double x = 0.5 * (lo + hi);
    return UncoveredPoint{x, w, "its left and right edges " + text(x) + " m ahead of the reference point"};
  };
  // [−behind, covered_to] of the edge is inside some disc; −inf until a disc contains the rear corner.
  double covered_to = -std::numeric_limits<double>::infinity();
  for (const Interval& iv : intervals) {
    if (iv.hi < std::max(covered_to, -f.behind)) continue;
    if (iv.lo > std::max(covered_to, -f.behind)) return gap(covered_to, iv.lo);
    covered_to = std::max(covered_to, iv.hi);
    if (covered_to >= f.ahead) return std::nullopt;
  }
  return gap(covered_to, f.ahead);
}

/// Empty when `discs` cover `box`, else why not, for a message: "the tractor's box (3.5 m ahead, 1 m
/// behind, 2 m wide) is not covered: the front-left corner (3.500, 1.000) lies outside every tractor
/// point's disc (radius = its clearance)". `box_name` says whose box it is ("the tractor's box").
inline std::optional<std::string> coverage_gap(const std::string& box_name, const Footprint& box, Body body,
                                               const std::vector<AxisDisc>& discs) {
  const std::optional<UncoveredPoint> gap = uncovered_point(box, discs);
  if (!gap) return std::nullopt;
  const std::string body_text = body_name(body);
  if (discs.empty())
    return box_name + " " + footprint_text(box) + " is not covered: the " + body_text + " has no barrier point";
  return box_name + " " + footprint_text(box) + " is not covered: " + gap->where + " lies outside every " + body_text +
         " point's disc (radius = its clearance)";
}

}  // namespace mcbf
