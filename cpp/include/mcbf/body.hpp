#pragma once
// Bodies of an articulated vehicle: planar poses and rectangular footprints.

#include <cmath>
#include <stdexcept>
#include <string>

namespace mcbf {

/// Which body of the tractor-trailer a quantity belongs to.
enum class Body : int { kTractor = 0, kTrailer = 1 };

constexpr int kNumBodies = 2;

inline const char* body_name(Body body) { return body == Body::kTractor ? "tractor" : "trailer"; }

/// Planar pose of a body's reference point (midpoint of its rear axle): position [m], heading [rad].
template <class S = double>
struct Pose2 {
  S x{}, y{}, heading{};
};

/// A point fixed on a body, `offset` metres ahead of its reference point along the body's axis.
template <class S>
struct Point2 {
  S x{}, y{};
};

/// Rectangle about a body's reference point, aligned with the body's axis. Distances in metres.
struct Footprint {
  double ahead = 3.5;   ///< from the reference point forward to the front edge
  double behind = 1.0;  ///< from the reference point back to the rear edge
  double width = 2.0;   ///< full width

  /// Throws std::invalid_argument naming the field when the rectangle is degenerate.
  void validate(const std::string& where) const {
    auto bad = [&](const char* key, double value, const char* expected) {
      throw std::invalid_argument(where + "." + key + " = " + std::to_string(value) + ": expected " + expected);
    };
    if (!std::isfinite(ahead)) bad("ahead", ahead, "a finite number");
    if (!std::isfinite(behind)) bad("behind", behind, "a finite number");
    if (!(std::isfinite(width) && width > 0)) bad("width", width, "a finite number > 0");
    if (!(ahead + behind > 0)) bad("ahead", ahead, "ahead + behind > 0");
  }
};

/// Default footprints: a tractor 4.5 m long and 2 m wide; a trailer whose box reaches forward to
/// 1 m behind the hitch (the hitch is l2 = 5.5 m ahead of the trailer axle in the paper).
inline Footprint default_tractor_footprint() { return Footprint{3.5, 1.0, 2.0}; }
inline Footprint default_trailer_footprint() { return Footprint{4.5, 1.0, 2.0}; }

}  // namespace mcbf
