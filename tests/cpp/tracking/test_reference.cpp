// The reference planner: path geometry, speed profile, and that the trajectory is one of the model.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>

#include "allocation_counter.hpp"
#include "mcbf/tracking/reference.hpp"
#include "turn90_path.hpp"

namespace mcbf {
namespace {

ReferenceConfig turn90(double speed = 4.0) {
  ReferenceConfig c = test::turn90_path(15.0, Pose2<double>{1.0, -2.0, 0.3});
  c.speed = speed;
  c.initial_speed = speed;
  return c;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Path, KeepsEveryTurnAngleAndRampsCurvature) {
  PathLimits lim;
  const std::vector<PathSegment> seg = {PathSegment::make_line(10.0), PathSegment::make_arc(15.0, M_PI / 2),
                                        PathSegment::make_arc(20.0, -M_PI / 3), PathSegment::make_line(5.0)};
  const Path path(0.2, seg, lim);
  const double total = 10.0 + 15.0 * M_PI / 2 + 20.0 * M_PI / 3 + 5.0;
  EXPECT_NEAR(path.length(), total, 1e-12);
  EXPECT_NEAR(path.heading(path.length()) - 0.2, M_PI / 2 - M_PI / 3, 1e-12);
  // Heading is the integral of curvature (trapezoid on a fine grid, independent of the closed form).
  double integral = 0.2, worst_rate = 0.0;
  const double ds = 1e-3;
  for (double s = 0.0; s < path.length() - ds / 2; s += ds) {
    integral += 0.5 * (path.curvature(s) + path.curvature(s + ds)) * ds;
    EXPECT_NEAR(path.heading(s + ds), integral, 1e-6);  // trapezoid error at the ramps' kinks
    worst_rate = std::max(worst_rate, std::abs(path.curvature(s + ds) - path.curvature(s)) / ds);
  }
  // The steering rate at the planned speed stays within the allowed share of ω1max.
  EXPECT_LE(lim.l1 * worst_rate * lim.speed, lim.rate_fraction * lim.omega1_max * (1 + 1e-6));
  EXPECT_GT(path.transition_length(0), 0.0);
  EXPECT_NEAR(path.curvature(10.0 + 15.0 * M_PI / 4), 1.0 / 15.0, 1e-15);
}

TEST(Path, RejectsWhatTheVehicleCannotDriveNamingTheSegment) {
  PathLimits lim;
  auto make = [&](std::vector<PathSegment> seg, double tl = 0.0) { return [=] { Path p(0.0, seg, lim, tl); }; };
  EXPECT_NE(
      error_of(make({PathSegment::make_line(10), PathSegment::make_arc(2.0, 1.0)})).find("segments[1].arc_radius = 2"),
      std::string::npos);
  // 9 m passes the steering limit (2.5/tan 0.784 = 2.5 m) but needs asin(5.5/9) > ψmax... no: 0.66 < 0.784.
  EXPECT_EQ(error_of(make({PathSegment::make_arc(9.0, 1.0)})), "");
  EXPECT_NE(error_of(make({PathSegment::make_arc(7.0, 1.0)})).find("psi_max"), std::string::npos);
  EXPECT_NE(error_of(make({PathSegment::make_line(-1)})).find("segments[0].line = -1"), std::string::npos);
  EXPECT_NE(error_of(make({PathSegment{1.0, 5.0, 1.0}})).find("segments[0].line"), std::string::npos);
  EXPECT_NE(error_of(make({PathSegment::make_arc(10.0, 0.0)})).find("segments[0].turn"), std::string::npos);
  EXPECT_NE(error_of(make({})).find("segments"), std::string::npos);
  // Too short a transition for ω1max, and a segment too short for its transitions.
  EXPECT_NE(error_of(make({PathSegment::make_line(10), PathSegment::make_arc(15.0, 1.0)}, 0.1))
                .find("transition_length = 0.1"),
            std::string::npos);
  EXPECT_NE(error_of(make({PathSegment::make_line(10), PathSegment::make_arc(15.0, 0.01), PathSegment::make_line(5)}))
                .find("segments[1]: length"),
            std::string::npos);
}

TEST(SpeedProfile, JerkLimitedWithinLimitsEndsAtRestBeforeTheEnd) {
  for (double v0 : {0.0, 1.0, 4.0, 6.0}) {
    SpeedProfileConfig c;
    c.initial_speed = v0;
    c.cruise_speed = 4.0;
    c.accel_max = 0.5;
    c.jerk_max = 1.25;
    c.distance = 100.0;
    const SpeedProfile p(c);
    const int n = p.num_cells();
    double max_a = 0, max_j = 0;
    for (int i = 0; i < n; ++i) {
      max_j = std::max(max_j, std::abs(p.jerk(i)));
      max_a = std::max(max_a, std::abs(p.accel(i + 1)));
      EXPECT_GE(p.speed(i), -1e-12);
      // The closed-form distance agrees with Simpson's rule on the speed (exact for the quadratic v(t)).
      const double v_mid = p.speed(i) + p.accel(i) * p.dt() / 2 + p.jerk(i) * p.dt() * p.dt() / 8;
      EXPECT_NEAR(p.distance(i + 1) - p.distance(i), p.dt() / 6 * (p.speed(i) + 4 * v_mid + p.speed(i + 1)), 1e-12);
      EXPECT_NEAR(p.accel(i + 1), p.accel(i) + p.jerk(i) * p.dt(), 1e-12);
    }
    EXPECT_LE(max_a, c.accel_max + 1e-12);
    EXPECT_LE(max_j, c.jerk_max + 1e-12);
    EXPECT_EQ(p.speed(n), 0.0);
    EXPECT_EQ(p.accel(n), 0.0);
    EXPECT_LE(p.distance(n), c.distance + 1e-9) << v0;
    EXPECT_GE(p.distance(n), c.distance - c.cruise_speed * c.dt - 1e-9) << v0;
  }
  SpeedProfileConfig short_path;
  short_path.initial_speed = 0.0;
  short_path.distance = 5.0;
  EXPECT_NE(error_of([&] { SpeedProfile p(short_path); }).find("lower the speed"), std::string::npos);
}

// Integrates the grid inputs from x_r(0) with RK4 at a much finer step: an independent check that the
// stored states are the model's trajectory (the error of the library's own integration shows here).
template <class Model>
double reintegration_error(const Reference<Model>& ref, int refine) {
  typename Model::State x = ref.grid_states()[0];
  double worst = 0.0;
  const double h = ref.grid_step() / refine;
  for (int i = 0; i < ref.num_cells(); ++i) {
    for (int k = 0; k < refine; ++k) x = rk4_step(ref.model(), x, ref.grid_inputs()[i], h);
    worst = std::max(worst, (x - ref.grid_states()[i + 1]).template lpNorm<Eigen::Infinity>());
  }
  return worst;
}

TEST(Reference, MsttrIsAnExactTrajectoryWithinTheLimits) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  EXPECT_LT(reintegration_error(ref, 16), 1e-9);
  const auto xmax = model.state_max();
  const auto umax = model.input_max();
  for (int i = 0; i < ref.num_cells(); ++i) {
    EXPECT_TRUE((ref.grid_inputs()[i].cwiseAbs().array() <= umax.array() * 0.5 + 1e-9).all()) << i;
    EXPECT_TRUE((ref.grid_states()[i].cwiseAbs().array() <= xmax.array()).all()) << i;
    EXPECT_EQ(ref.grid_inputs()[i][Msttr::kOmega2], 0.0);
  }
  // The heading follows the path's heading at the distance travelled.
  const auto& xf = ref.grid_states().back();
  EXPECT_NEAR(xf[Msttr::kTheta], ref.path().heading(ref.grid_distance().back()), 1e-4);
  EXPECT_NEAR(xf[Msttr::kTheta], 0.3 + M_PI / 2, 1e-4);
  EXPECT_EQ(xf[Msttr::kV], 0.0);
}

TEST(Reference, SsttrIsAnExactTrajectoryWithTheRateLimit) {
  const Ssttr model;
  const Reference<Ssttr> ref(model, turn90());
  EXPECT_LT(reintegration_error(ref, 16), 1e-9);
  const double rate = model.params().limits.omega1_max * ref.grid_step();
  for (int i = 1; i < ref.num_cells(); ++i)
    EXPECT_LE(std::abs(ref.grid_inputs()[i][1] - ref.grid_inputs()[i - 1][1]), 0.5 * rate + 1e-9) << i;
  // Heading exact at grid instants by construction of tan δ1.
  for (int i = 0; i <= ref.num_cells(); i += 50)
    EXPECT_NEAR(ref.grid_states()[i][Ssttr::kTheta], ref.path().heading(ref.grid_distance()[i]), 1e-9);
}

TEST(Reference, SamplesBetweenGridInstantsAndHoldsTheEnd) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  Msttr::State x;
  Msttr::Input u;
  test::AllocationCounter counter;
  double worst = 0.0;
  for (int i = 0; i < ref.num_cells(); i += 7) {
    ref.sample((i + 1) * ref.grid_step(), x, u);
    worst = std::max(worst, (x - ref.grid_states()[i + 1]).lpNorm<Eigen::Infinity>());
    // Between grid instants: integrating the held input in one fine sweep gives the same state.
    const double tau = 0.37 * ref.grid_step();
    ref.sample(i * ref.grid_step() + tau, x, u);
    Msttr::State y = ref.grid_states()[i];
    for (int k = 0; k < 64; ++k) y = rk4_step(model, y, ref.grid_inputs()[i], tau / 64);
    worst = std::max(worst, (x - y).lpNorm<Eigen::Infinity>());
    EXPECT_EQ(u, ref.grid_inputs()[i]);
  }
  ref.sample(ref.duration() + 5.0, x, u);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_LT(worst, 1e-11);
  EXPECT_EQ(x, ref.grid_states().back());
  EXPECT_EQ(u, Msttr::Input::Zero());
  EXPECT_TRUE(model.dynamics(x, u).isZero(0.0));  // the held pose is an equilibrium
  ref.sample(-1.0, x, u);
  EXPECT_EQ(x, ref.grid_states().front());
}

TEST(Reference, NoStopRunsOutPastTheEndAndStillEndsAtRest) {
  ReferenceConfig c = turn90();
  c.stop_at_end = false;
  c.run_out_time = 5.0;
  const Ssttr model;
  const Reference<Ssttr> ref(model, c);
  EXPECT_GT(ref.grid_distance().back(), ref.path().length() + 4.0 * 5.0 - 0.05);
  EXPECT_EQ(ref.grid_states().back()[Ssttr::kV], 0.0);
}

TEST(Reference, ConfigurationErrorsNameTheKey) {
  const Msttr model;
  ReferenceConfig c = turn90();
  c.speed = 25.0;
  EXPECT_NE(error_of([&] { Reference<Msttr> r(model, c); }).find("reference.speed = 25"), std::string::npos);
  c = turn90();
  c.initial_speed = -1.0;
  EXPECT_NE(error_of([&] { Reference<Msttr> r(model, c); }).find("reference.initial_speed"), std::string::npos);
  c = turn90();
  c.segments[1].arc_radius = 1.0;
  EXPECT_NE(error_of([&] {
              Reference<Msttr> r(model, c, "scenario.reference");
            }).find("scenario.reference.segments[1].arc_radius"),
            std::string::npos);
}

}  // namespace
}  // namespace mcbf
