#pragma once
// A jerk-limited speed profile on a uniform time grid.
//
// The jerk is piecewise constant, one value per grid cell, so speed, acceleration and distance are
// polynomials inside every cell and are accumulated in closed form. Every switching instant lies on
// the grid: the S-curve durations of the textbook profile are rounded up to whole cells and the peak
// acceleration and jerk are lowered to match, so the limits still hold and the speed change is exact.
//
//   [accelerate (or brake) from the initial to the cruise speed] [cruise] [brake to rest]
//
// The brake starts at the last grid instant that lets the vehicle stop before `distance`, so the
// profile ends at rest between 0 and cruise·dt short of `distance` (at most 4 cm at 4 m/s, 0.01 s).

#include <string>
#include <vector>

namespace mcbf {

/// Inputs of a speed profile. Limits must already include any margin left for the tracker.
struct SpeedProfileConfig {
  double initial_speed = 4.0;  ///< [m/s] >= 0
  double cruise_speed = 4.0;   ///< [m/s] > 0
  double accel_max = 0.5;      ///< [m/s²] > 0
  double jerk_max = 1.25;      ///< [m/s³] > 0
  double distance = 100.0;     ///< distance to cover before standing still [m] > 0
  double dt = 0.01;            ///< grid step [s] > 0
};

/// The profile as one jerk value per grid cell, with speed, acceleration and distance at every
/// grid instant t_i = i·dt (i = 0..num_cells()).
class SpeedProfile {
 public:
  /// Throws std::invalid_argument naming `where`.key when a value is out of range or the distance is
  /// too short to reach the cruise speed and stop again.
  explicit SpeedProfile(const SpeedProfileConfig& config, const std::string& where = "reference");

  int num_cells() const { return static_cast<int>(jerk_.size()); }
  double dt() const { return dt_; }
  double jerk(int cell) const { return jerk_[cell]; }
  double speed(int i) const { return v_[i]; }
  double accel(int i) const { return a_[i]; }
  double distance(int i) const { return s_[i]; }
  /// Peak |a| and |J| actually used (<= the limits).
  double peak_accel() const { return peak_accel_; }
  double peak_jerk() const { return peak_jerk_; }

 private:
  void append_change(double from, double to, double accel_max, double jerk_max);
  void append_constant(int cells);
  double dt_;
  std::vector<double> jerk_, v_, a_, s_;
  double peak_accel_ = 0.0, peak_jerk_ = 0.0;
};

}  // namespace mcbf
