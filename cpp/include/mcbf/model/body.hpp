#pragma once
// Bodies of an articulated vehicle: planar poses and rectangular footprints.

#include <Eigen/Core>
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

/// The vector and matrix types of a model with Nx states and Nu inputs, templated on the scalar
/// (double, or the Taylor series and dual numbers of mcbf/ad/).
template <int Nx, int Nu>
struct StateSpace {
  static constexpr int kNx = Nx;
  static constexpr int kNu = Nu;
  template <class S>
  using StateT = Eigen::Matrix<S, Nx, 1>;
  template <class S>
  using InputT = Eigen::Matrix<S, Nu, 1>;
  template <class S>
  using InputMatrixT = Eigen::Matrix<S, Nx, Nu>;
  using State = StateT<double>;
  using Input = InputT<double>;
  using StateMatrix = Eigen::Matrix<double, Nx, Nx>;
  using InputMatrix = InputMatrixT<double>;
};

/// Throws std::invalid_argument "<where>.<key> = <value>: expected a finite number > 0" unless it is.
inline void require_positive(const std::string& where, const char* key, double value) {
  if (!(std::isfinite(value) && value > 0))
    throw std::invalid_argument(where + "." + key + " = " + std::to_string(value) + ": expected a finite number > 0");
}

/// The planar kinematics every tractor-trailer model shares: the tractor's reference point (x1, y1)
/// with heading θ, and the trailer hitched there, l2 ahead of its own reference point, at
/// articulation ψ (tractor heading minus trailer heading), so p2 = p1 − l2 [cos(θ−ψ), sin(θ−ψ)].
/// `Model` derives from it and provides params() with l2, tractor and trailer; `Layout` holds the
/// state's size and the indices kX1, kY1, kTheta, kPsi. Templated on the scalar, so that the barrier
/// code runs it on Taylor series and dual numbers.
template <class Model, class Layout>
class TractorTrailerBodies {
 public:
  template <class S>
  using StateOf = Eigen::Matrix<S, Layout::kNx, 1>;

  /// Pose of a body's reference point.
  template <class S>
  Pose2<S> pose(const StateOf<S>& x, Body body) const {
    using std::cos;
    using std::sin;
    if (body == Body::kTractor) return Pose2<S>{x[Layout::kX1], x[Layout::kY1], x[Layout::kTheta]};
    const double l2 = self().params().l2;
    const S heading = x[Layout::kTheta] - x[Layout::kPsi];
    return Pose2<S>{x[Layout::kX1] - l2 * cos(heading), x[Layout::kY1] - l2 * sin(heading), heading};
  }

  /// A point fixed on a body, `offset` metres ahead of the body's reference point.
  template <class S>
  Point2<S> body_point(const StateOf<S>& x, Body body, double offset) const {
    using std::cos;
    using std::sin;
    const Pose2<S> q = pose(x, body);
    if (offset == 0.0) return Point2<S>{q.x, q.y};
    return Point2<S>{q.x + offset * cos(q.heading), q.y + offset * sin(q.heading)};
  }

  /// Both bodies' reference points and their headings' cosine and sine: the points of one state from
  /// one sincos per body. frame_point(frames(x), body, offset) == body_point(x, body, offset), bit for bit.
  struct Frames {
    double x[kNumBodies], y[kNumBodies], cos[kNumBodies], sin[kNumBodies];
  };
  Frames frames(const StateOf<double>& x) const {
    Frames f;
    const double th = x[Layout::kTheta], heading = x[Layout::kTheta] - x[Layout::kPsi];
    f.cos[0] = std::cos(th);
    f.sin[0] = std::sin(th);
    f.cos[1] = std::cos(heading);
    f.sin[1] = std::sin(heading);
    const double l2 = self().params().l2;
    f.x[0] = x[Layout::kX1];
    f.y[0] = x[Layout::kY1];
    f.x[1] = x[Layout::kX1] - l2 * f.cos[1];
    f.y[1] = x[Layout::kY1] - l2 * f.sin[1];
    return f;
  }
  static Point2<double> frame_point(const Frames& f, Body body, double offset) {
    const int b = static_cast<int>(body);
    if (offset == 0.0) return Point2<double>{f.x[b], f.y[b]};
    return Point2<double>{f.x[b] + offset * f.cos[b], f.y[b] + offset * f.sin[b]};
  }

  const Footprint& footprint(Body body) const {
    return body == Body::kTractor ? self().params().tractor : self().params().trailer;
  }

 private:
  const Model& self() const { return static_cast<const Model&>(*this); }
};

}  // namespace mcbf
