#pragma once
// A planar reference path of straight lines and circular arcs joined by clothoids.
//
// The path is described by its curvature κ(s) as a function of arc length s: constant on each line
// (κ = 0) and arc (κ = ±1/R), with a linear ramp (a clothoid) of length L_t centred on every junction
// where the curvature changes. Centring the ramp keeps ∫κ ds, so every arc still turns by exactly
// its turn angle; the path's corners are rounded by a few centimetres instead. The first segment
// starts, and the last one ends, at its own curvature (no ramp at the ends).
//
// Positions on the path are not needed to build a reference (the vehicle model is integrated); the
// path provides κ(s) and the heading θ(s) = θ0 + ∫κ ds in closed form.

#include <stdexcept>
#include <string>
#include <vector>

namespace mcbf {

/// One segment of a path: a line of length `line` (> 0), or an arc of radius `arc_radius` (> 0)
/// turning by `turn` radians (positive = left). Exactly one of the two kinds must be given. The
/// fields mirror the scenario file's keys (`line`, `arc_radius`, `turn_deg` · π/180).
struct PathSegment {
  double line = 0.0;        ///< length of a straight segment [m]
  double arc_radius = 0.0;  ///< radius of an arc [m]
  double turn = 0.0;        ///< signed turn of an arc [rad]

  static PathSegment make_line(double length) { return PathSegment{length, 0.0, 0.0}; }
  static PathSegment make_arc(double radius, double turn_rad) { return PathSegment{0.0, radius, turn_rad}; }
  bool is_arc() const { return arc_radius > 0.0; }
  /// Arc length of the segment [m].
  double length() const;
  /// Signed curvature [1/m].
  double curvature() const;
};

/// What limits the shape of the path: curvature (from the steering limit), the rate of change of
/// curvature (from the steering-rate limit at the planned speed) and the articulation at steady state.
struct PathLimits {
  double l1 = 2.5;             ///< tractor wheelbase [m]
  double l2 = 5.5;             ///< hitch to trailer axle [m]
  double delta1_max = 0.784;   ///< |δ1| [rad]
  double omega1_max = 1.5;     ///< |δ̇1| [rad/s]
  double psi_max = 0.784;      ///< |ψ| [rad]
  double speed = 4.0;          ///< the highest speed planned on the path [m/s]
  double rate_fraction = 0.5;  ///< share of ω1max a transition may use (the rest is the tracker's)
};

/// A validated line/arc/clothoid path. Immutable after construction; queries are allocation-free.
class Path {
 public:
  /// Builds the curvature profile. `transition_length` > 0 sets every clothoid's length; 0 chooses,
  /// per junction, the shortest one for which |δ̇1| <= rate_fraction·ω1max at `limits.speed`.
  /// Throws std::invalid_argument naming `where`.segments[i] and the key for a segment that is
  /// malformed, needs more steering than δ1max, more articulation than ψmax at steady state, or is too
  /// short for its transitions; and naming `where`.transition_length when it is too short for ω1max.
  Path(double start_heading, const std::vector<PathSegment>& segments, const PathLimits& limits,
       double transition_length = 0.0, const std::string& where = "reference");

  /// Total arc length [m].
  double length() const { return knot_s_.back(); }
  /// κ(s); constant continuation beyond both ends.
  double curvature(double s) const;
  /// θ(s) = θ0 + ∫0^s κ; beyond the end, continued with the final curvature.
  double heading(double s) const;
  /// Curvature at the start (the vehicle starts in steady state on it).
  double initial_curvature() const { return knot_k_.front(); }
  double final_curvature() const { return knot_k_.back(); }
  /// Length of the clothoid between segments i and i+1 (0 where the curvature does not change).
  double transition_length(int i) const { return transitions_[i]; }
  int num_segments() const { return static_cast<int>(transitions_.size()) + 1; }

 private:
  int interval(double s) const;  // index j with knot_s_[j] <= s < knot_s_[j+1], clamped
  double start_heading_;
  std::vector<double> knot_s_, knot_k_, knot_heading_;  // piecewise-linear κ(s), θ at each knot
  std::vector<double> transitions_;
};

}  // namespace mcbf
