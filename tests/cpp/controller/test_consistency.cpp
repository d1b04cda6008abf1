// The consistency monitor: an exact world never trips it, a world within the declared uncertainty
// does not either (sampled), and undeclared noise, delay or wheelbase error the controller can see
// does, and stays latched.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mcbf/controller/consistency.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

using mcbf::DeclaredUncertainty;
using mcbf::Msttr;
using mcbf::ObstacleView;
using Monitor = mcbf::ConsistencyMonitor<Msttr, 4>;

struct World {
  Msttr truth = Msttr(mcbf::MsttrParams{});  // the vehicle driven
  double noise[8] = {};                      // uniform state noise half-widths of the measurement
  int delay_steps = 0;                       // actuation delay in 0.01 s sub-steps
};

// Drives `world` for 20 s, weaving, with a command every 0.2 s; returns the first time the monitor
// latched (or -1).
double drive(const World& world, Monitor& monitor, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double dt = 0.01;  // the plant's sub-step; a command every 0.2 s
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 4.0;
  std::vector<Msttr::Input> issued;  // per sub-step, the command issued by then
  Msttr::Input command = Msttr::Input::Zero();
  const int steps = static_cast<int>(20.0 / dt);
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    if (k % 20 == 0) {
      Msttr::State measured = x;
      for (int i = 0; i < 8; ++i) measured[i] += world.noise[i] * unit(rng);
      if (monitor.check(t, measured, ObstacleView{})) return monitor.first_time();
      // Weaving at about 4 m/s: the speed and both steering angles follow slow sines.
      command << -(x[Msttr::kV] - 4.0 - std::sin(0.3 * t)) - 1.5 * x[Msttr::kA],
          2.0 * (0.4 * std::sin(0.5 * t) - x[Msttr::kDelta1]), 2.0 * (0.15 * std::cos(0.5 * t) - x[Msttr::kDelta2]);
      for (int i = 0; i < 3; ++i) command[i] = std::clamp(command[i], -Msttr{}.input_max()[i], Msttr{}.input_max()[i]);
      monitor.commanded(t, command);
    }
    issued.push_back(command);
    const int j = k - world.delay_steps;
    const Msttr::Input applied = j >= 0 ? issued[j] : Msttr::Input::Zero();
    x = mcbf::rk4_step(world.truth, x, applied, dt);
  }
  return -1.0;
}

Msttr::State bounds(double position, double speed, double angle) {
  Msttr::State e = Msttr::State::Zero();
  e << position, position, speed, speed, angle, angle, angle, angle;
  return e;
}

TEST(ConsistencyMonitor, AnExactWorldNeverTripsIt) {
  Monitor monitor(Msttr{}, Msttr::State::Zero(), DeclaredUncertainty{}, true);
  const double t = drive(World{}, monitor, 1);
  EXPECT_EQ(t, -1.0) << "excess " << monitor.excess() << " at state " << monitor.index();
}

TEST(ConsistencyMonitor, DeclaredNoiseWithinItsBoundsDoesNotTripIt) {
  World w;
  for (int i = 0; i < 8; ++i) w.noise[i] = i < 2 ? 0.3 : (i < 4 ? 0.2 : 0.05);
  DeclaredUncertainty u;
  u.position = std::hypot(0.3, 0.3);
  for (unsigned seed = 0; seed < 20; ++seed) {
    Monitor monitor(Msttr{}, bounds(0.3, 0.2, 0.05), u, true);
    EXPECT_EQ(drive(w, monitor, seed), -1.0)
        << "seed " << seed << ": state " << monitor.index() << " by " << monitor.excess();
  }
}

TEST(ConsistencyMonitor, UndeclaredNoiseTripsItAndStaysLatched) {
  World w;
  w.noise[0] = w.noise[1] = 0.2;
  Monitor monitor(Msttr{}, Msttr::State::Zero(), DeclaredUncertainty{}, true);
  const double first = drive(w, monitor, 2);
  EXPECT_GE(first, 0.0);
  EXPECT_LE(first, 0.4);  // the second measurement already cannot be explained
  EXPECT_EQ(monitor.what(), mcbf::Inconsistency::kState);
  Msttr::State x = Msttr::State::Zero();
  EXPECT_TRUE(monitor.check(100.0, x, ObstacleView{}));  // latched
  monitor.reset();
  EXPECT_FALSE(monitor.exceeded());
}

TEST(ConsistencyMonitor, ActuationDelayIsSeenUnlessDeclared) {
  World w;
  w.delay_steps = 10;  // 0.1 s
  Monitor undeclared(Msttr{}, Msttr::State::Zero(), DeclaredUncertainty{}, true);
  EXPECT_GE(drive(w, undeclared, 3), 0.0);
  DeclaredUncertainty u;
  u.delay = 0.1;
  Monitor declared(Msttr{}, Msttr::State::Zero(), u, true);
  EXPECT_EQ(drive(w, declared, 3), -1.0) << "state " << declared.index() << " by " << declared.excess();
}

TEST(ConsistencyMonitor, WheelbaseErrorIsSeenUnlessItsIntervalIsDeclared) {
  mcbf::MsttrParams p;
  p.l1 = 2.75;
  p.l2 = 6.05;
  World w;
  w.truth = Msttr(p);
  Monitor undeclared(Msttr{}, Msttr::State::Zero(), DeclaredUncertainty{}, true);
  EXPECT_GE(drive(w, undeclared, 4), 0.0);
  DeclaredUncertainty u;
  u.l1_low = 2.25;
  u.l1_high = 2.75;
  u.l2_low = 4.95;
  u.l2_high = 6.05;
  Monitor declared(Msttr{}, Msttr::State::Zero(), u, true);
  EXPECT_EQ(drive(w, declared, 4), -1.0) << "state " << declared.index() << " by " << declared.excess();
}

TEST(ConsistencyMonitor, AnObstacleThatJumpsTripsIt) {
  Monitor monitor(Msttr{}, Msttr::State::Zero(), DeclaredUncertainty{}, true);
  Msttr::State x = Msttr::State::Zero();
  mcbf::Obstacle o[1] = {{10.0, 0.0, 1.0, 1.0, 0.0}};
  monitor.commanded(0.0, Msttr::Input::Zero());
  EXPECT_FALSE(monitor.check(0.0, x, ObstacleView{o, 1}));
  o[0].x = 10.2;  // moved as its velocity says (x itself stands still)
  EXPECT_FALSE(monitor.check(0.2, x, ObstacleView{o, 1}));
  o[0].x = 10.9;  // 0.5 m more than it should
  EXPECT_TRUE(monitor.check(0.4, x, ObstacleView{o, 1}));
  EXPECT_EQ(monitor.what(), mcbf::Inconsistency::kObstacle);
}

TEST(ConsistencyMonitor, DisabledItNeverTrips) {
  World w;
  w.noise[0] = 1.0;
  Monitor monitor(Msttr{}, Msttr::State::Zero(), DeclaredUncertainty{}, false);
  EXPECT_EQ(drive(w, monitor, 5), -1.0);
}

}  // namespace
