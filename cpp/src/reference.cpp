// The non-template parts of the reference planner: the clothoid path and the speed profile.

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mcbf/tracking/path.hpp"
#include "mcbf/tracking/speed_profile.hpp"

namespace mcbf {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

[[noreturn]] void fail(const std::string& where, const std::string& key, double value, const std::string& why) {
  throw std::invalid_argument(where + "." + key + " = " + num(value) + ": " + why);
}

}  // namespace

double PathSegment::length() const { return is_arc() ? arc_radius * std::abs(turn) : line; }

double PathSegment::curvature() const {
  if (!is_arc()) return 0.0;
  return turn > 0 ? 1.0 / arc_radius : -1.0 / arc_radius;
}

Path::Path(double start_heading, const std::vector<PathSegment>& segments, const PathLimits& lim,
           double transition_length, const std::string& where)
    : start_heading_(start_heading) {
  if (segments.empty()) throw std::invalid_argument(where + ".segments: expected at least one segment");
  if (!(std::isfinite(transition_length) && transition_length >= 0.0))
    fail(where, "transition_length", transition_length, "expected a number >= 0 (0 = automatic)");
  const int n = static_cast<int>(segments.size());
  std::vector<double> kappa(n), length(n);
  for (int i = 0; i < n; ++i) {
    const PathSegment& g = segments[i];
    const std::string key = "segments[" + std::to_string(i) + "]";
    if (g.is_arc()) {
      if (!std::isfinite(g.arc_radius)) fail(where, key + ".arc_radius", g.arc_radius, "expected a finite radius > 0");
      if (!(std::isfinite(g.turn) && g.turn != 0.0))
        fail(where, key + ".turn", g.turn, "expected a finite, non-zero turn angle for an arc");
      if (g.line != 0.0) fail(where, key + ".line", g.line, "a segment is either a line or an arc, not both");
      const double delta = std::atan(lim.l1 / g.arc_radius);
      if (delta > lim.delta1_max)
        fail(where, key + ".arc_radius", g.arc_radius,
             "needs steering |delta1| = atan(l1/R) = " + num(delta) + " rad > delta1_max = " + num(lim.delta1_max) +
                 " rad; the radius must be >= l1/tan(delta1_max) = " + num(lim.l1 / std::tan(lim.delta1_max)) + " m");
      // At steady state on the arc sin ψ = l2/R (ψ̇ = 0 with δ2 = 0).
      if (lim.l2 / g.arc_radius >= std::sin(lim.psi_max))
        fail(where, key + ".arc_radius", g.arc_radius,
             "needs articulation |psi| = asin(l2/R) above psi_max = " + num(lim.psi_max) +
                 " rad; the radius must be > l2/sin(psi_max) = " + num(lim.l2 / std::sin(lim.psi_max)) + " m");
    } else {
      if (!(std::isfinite(g.line) && g.line > 0.0))
        fail(where, key + ".line", g.line, "expected a finite length > 0 (or arc_radius > 0 and a turn for an arc)");
      if (g.turn != 0.0) fail(where, key + ".turn", g.turn, "a line has no turn (give arc_radius for an arc)");
      if (g.arc_radius != 0.0) fail(where, key + ".arc_radius", g.arc_radius, "expected a radius > 0 for an arc");
    }
    kappa[i] = g.curvature();
    length[i] = g.length();
  }
  // Clothoid lengths: δ = atan(l1 κ) gives |δ̇| = l1 |κ'| v / (1 + l1²κ²) <= l1 |Δκ| v / L.
  transitions_.assign(n - 1, 0.0);
  for (int i = 0; i + 1 < n; ++i) {
    const double dk = std::abs(kappa[i + 1] - kappa[i]);
    if (dk == 0.0) continue;
    const double needed = lim.l1 * dk * lim.speed / (lim.rate_fraction * lim.omega1_max);
    if (transition_length > 0.0) {
      if (transition_length < needed * (1.0 - 1e-12))
        fail(where, "transition_length", transition_length,
             "the transition from segments[" + std::to_string(i) + "] to segments[" + std::to_string(i + 1) +
                 "] needs >= " + num(needed) + " m to keep |omega1| <= " + num(lim.rate_fraction) +
                 " * omega1_max at " + num(lim.speed) + " m/s");
      transitions_[i] = transition_length;
    } else {
      transitions_[i] = needed;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double used = (i > 0 ? transitions_[i - 1] / 2 : 0.0) + (i + 1 < n ? transitions_[i] / 2 : 0.0);
    if (length[i] < used)
      throw std::invalid_argument(where + ".segments[" + std::to_string(i) + "]: length " + num(length[i]) +
                                  " m is shorter than the halves of its clothoid transitions (" + num(used) +
                                  " m); lengthen it, lower the speed or the transition_length");
  }
  // Knots of the piecewise-linear κ(s).
  knot_s_.push_back(0.0);
  knot_k_.push_back(kappa[0]);
  double s = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    s += length[i];
    if (transitions_[i] == 0.0) continue;
    knot_s_.push_back(s - transitions_[i] / 2);
    knot_k_.push_back(kappa[i]);
    knot_s_.push_back(s + transitions_[i] / 2);
    knot_k_.push_back(kappa[i + 1]);
  }
  s += length[n - 1];
  knot_s_.push_back(s);
  knot_k_.push_back(kappa[n - 1]);
  knot_heading_.resize(knot_s_.size());
  knot_heading_[0] = start_heading;
  for (size_t j = 0; j + 1 < knot_s_.size(); ++j)
    knot_heading_[j + 1] = knot_heading_[j] + 0.5 * (knot_k_[j] + knot_k_[j + 1]) * (knot_s_[j + 1] - knot_s_[j]);
}

int Path::interval(double s) const {
  // Last knot with knot_s_ <= s, never the final knot (so j + 1 is valid).
  const auto it = std::upper_bound(knot_s_.begin(), knot_s_.end(), s);
  int j = static_cast<int>(it - knot_s_.begin()) - 1;
  return std::clamp(j, 0, static_cast<int>(knot_s_.size()) - 2);
}

double Path::curvature(double s) const {
  if (!(s > 0.0)) return knot_k_.front();
  if (s >= knot_s_.back()) return knot_k_.back();
  const int j = interval(s);
  const double len = knot_s_[j + 1] - knot_s_[j];
  if (len <= 0.0) return knot_k_[j + 1];
  return knot_k_[j] + (knot_k_[j + 1] - knot_k_[j]) * (s - knot_s_[j]) / len;
}

double Path::heading(double s) const {
  if (!(s > 0.0)) return start_heading_ + knot_k_.front() * s;
  if (s >= knot_s_.back()) return knot_heading_.back() + knot_k_.back() * (s - knot_s_.back());
  const int j = interval(s);
  const double len = knot_s_[j + 1] - knot_s_[j];
  const double d = s - knot_s_[j];
  if (len <= 0.0) return knot_heading_[j];
  return knot_heading_[j] + knot_k_[j] * d + 0.5 * (knot_k_[j + 1] - knot_k_[j]) / len * d * d;
}

namespace {

/// An S-curve speed change of |dv| on the grid: nj cells of jerk J, na cells of constant
/// acceleration, nj cells of −J (durations rounded up to whole cells, peaks lowered to match).
struct Change {
  int nj = 0, na = 0;
  double jerk = 0.0, accel = 0.0;
  int cells() const { return 2 * nj + na; }
};

Change plan_change(double dv, double accel_max, double jerk_max, double dt) {
  Change c;
  dv = std::abs(dv);
  if (dv == 0.0) return c;
  const double tj = std::min(accel_max / jerk_max, std::sqrt(dv / jerk_max));
  const double ta = std::max(0.0, dv / accel_max - tj);
  c.nj = std::max(1, static_cast<int>(std::ceil(tj / dt - 1e-9)));
  c.na = std::max(0, static_cast<int>(std::ceil(ta / dt - 1e-9)));
  // With ramps of nj·dt and a plateau of na·dt: dv = a·(nj + na)·dt.
  c.accel = dv / ((c.nj + c.na) * dt);
  c.jerk = c.accel / (c.nj * dt);
  return c;
}

/// Duration of that change before rounding to cells [s] (finite for finite, positive limits).
double change_time(double dv, double accel_max, double jerk_max) {
  dv = std::abs(dv);
  if (dv == 0.0) return 0.0;
  const double tj = std::min(accel_max / jerk_max, std::sqrt(dv / jerk_max));
  return 2.0 * tj + std::max(0.0, dv / accel_max - tj);
}

/// Most cells a profile may have: the reference keeps a state per cell, so its memory and build time
/// grow with the path's duration (10^6 cells: 2.8 h at the default 0.01 s, ~150 MB for the MSTTR).
/// Beyond it, the cell counts would also overflow int (a 10^9 m line; found by tests/fuzz).
constexpr double kMaxCells = 1e6;

}  // namespace

SpeedProfile::SpeedProfile(const SpeedProfileConfig& c, const std::string& where) : dt_(c.dt) {
  if (!(std::isfinite(c.initial_speed) && c.initial_speed >= 0.0))
    fail(where, "initial_speed", c.initial_speed, "expected a number >= 0");
  if (!(std::isfinite(c.cruise_speed) && c.cruise_speed > 0.0))
    fail(where, "speed", c.cruise_speed, "expected a number > 0");
  if (!(std::isfinite(c.accel_max) && c.accel_max > 0.0))
    fail(where, "accel_max", c.accel_max, "expected a number > 0");
  if (!(std::isfinite(c.jerk_max) && c.jerk_max > 0.0)) fail(where, "jerk_max", c.jerk_max, "expected a number > 0");
  if (!(std::isfinite(c.distance) && c.distance > 0.0)) fail(where, "distance", c.distance, "expected a number > 0");
  if (!(std::isfinite(c.dt) && c.dt > 0.0)) fail(where, "grid_step", c.dt, "expected a number > 0");
  const double duration = change_time(c.cruise_speed - c.initial_speed, c.accel_max, c.jerk_max) +
                          c.distance / c.cruise_speed + change_time(c.cruise_speed, c.accel_max, c.jerk_max);
  if (!(duration / c.dt <= kMaxCells))
    throw std::invalid_argument(where + ": the reference takes " + num(duration) + " s (" + num(duration / c.dt) +
                                " cells of " + num(c.dt) + " s), more than the " + num(kMaxCells) +
                                " cells a reference may have; shorten the path or raise the speed and its limits");
  v_.push_back(c.initial_speed);
  a_.push_back(0.0);
  s_.push_back(0.0);
  append_change(c.initial_speed, c.cruise_speed, c.accel_max, c.jerk_max);
  // A symmetric S-curve covers (mean of its end speeds) × (its duration).
  const Change stop = plan_change(c.cruise_speed, c.accel_max, c.jerk_max, c.dt);
  const double stop_distance = 0.5 * c.cruise_speed * stop.cells() * c.dt;
  const double cruise = c.distance - s_.back() - stop_distance;
  if (cruise < -1e-9)
    throw std::invalid_argument(where + ": the path is " + num(c.distance) + " m long, but reaching " +
                                num(c.cruise_speed) + " m/s and stopping again takes " +
                                num(s_.back() + stop_distance) + " m; lower the speed or lengthen the path");
  append_constant(static_cast<int>(std::floor(std::max(0.0, cruise) / (c.cruise_speed * c.dt))));
  append_change(c.cruise_speed, 0.0, c.accel_max, c.jerk_max);
}

void SpeedProfile::append_change(double from, double to, double accel_max, double jerk_max) {
  const Change c = plan_change(to - from, accel_max, jerk_max, dt_);
  if (c.cells() == 0) return;
  const double sign = to > from ? 1.0 : -1.0;
  peak_accel_ = std::max(peak_accel_, c.accel);
  peak_jerk_ = std::max(peak_jerk_, c.jerk);
  for (int k = 0; k < c.cells(); ++k) {
    const double j = k < c.nj ? sign * c.jerk : (k < c.nj + c.na ? 0.0 : -sign * c.jerk);
    const double v = v_.back(), a = a_.back();
    jerk_.push_back(j);
    s_.push_back(s_.back() + v * dt_ + 0.5 * a * dt_ * dt_ + j * dt_ * dt_ * dt_ / 6.0);
    v_.push_back(v + a * dt_ + 0.5 * j * dt_ * dt_);
    a_.push_back(a + j * dt_);
  }
  // The change ends exactly at the target with zero acceleration; drop the round-off.
  v_.back() = to;
  a_.back() = 0.0;
}

void SpeedProfile::append_constant(int cells) {
  for (int k = 0; k < cells; ++k) {
    const double v = v_.back();
    jerk_.push_back(0.0);
    s_.push_back(s_.back() + v * dt_);
    v_.push_back(v);
    a_.push_back(0.0);
  }
}

}  // namespace mcbf
