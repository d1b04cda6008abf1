// The simulated world's sensing and actuation: seeded and reproducible, noise within clip·σ with
// the σ asked for, measurements as old as the delay, drops at their rate; commands applied a delay
// late and through a first-order lag.
#include <gtest/gtest.h>

#include <cmath>

#include "mcbf/model/msttr.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/sim/actuation.hpp"
#include "mcbf/sim/sensing.hpp"

namespace {

using mcbf::Msttr;

mcbf::Scenario noisy(int64_t seed) {
  mcbf::Scenario s;
  s.simulation.seed = seed;
  s.sensing.state_noise.values = {{"x1", 0.2}, {"theta", 0.04}};
  s.sensing.obstacle_position_noise = 0.3;
  s.sensing.clip = 2.0;
  s.obstacles = {mcbf::Obstacle{10.0, 5.0, 1.0, 0.0, 0.0}};
  return s;
}

TEST(Sensing, NoiseIsSeededTruncatedAndOfTheRightSize) {
  mcbf::Sensing<Msttr> a(noisy(42), 1, 0.01), b(noisy(42), 1, 0.01), c(noisy(43), 1, 0.01);
  Msttr::State truth = Msttr::State::Zero();
  double sum2 = 0.0, max_x = 0.0, max_o = 0.0;
  bool differs = false;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    a.record(k, truth);
    b.record(k, truth);
    c.record(k, truth);
    Msttr::State xa, xb, xc;
    mcbf::ObstacleView oa, ob, oc;
    ASSERT_TRUE(a.measure(k, 0.01 * k, xa, oa));
    ASSERT_TRUE(b.measure(k, 0.01 * k, xb, ob));
    ASSERT_TRUE(c.measure(k, 0.01 * k, xc, oc));
    EXPECT_EQ(xa, xb);
    EXPECT_EQ(oa[0].x, ob[0].x);
    differs |= xa[0] != xc[0];
    EXPECT_EQ(xa[Msttr::kY1], 0.0);  // no noise asked for
    sum2 += xa[0] * xa[0];
    max_x = std::max(max_x, std::abs(xa[0]));
    max_o = std::max(max_o, std::hypot(oa[0].x - 10.0, oa[0].y - 5.0));
  }
  EXPECT_TRUE(differs);
  EXPECT_LE(max_x, 2.0 * 0.2);
  EXPECT_GT(max_x, 1.9 * 0.2);
  EXPECT_LE(max_o, std::sqrt(2.0) * 2.0 * 0.3);
  // The standard deviation of N(0, σ²) truncated at ±2σ is 0.880 σ.
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.880 * 0.2, 0.01);
}

TEST(Sensing, MeasurementsAreAsOldAsTheDelayAndDropAtTheirRate) {
  mcbf::Scenario s;
  s.sensing.delay = 0.05;
  s.sensing.drop_probability = 0.25;
  mcbf::Sensing<Msttr> sensing(s, 0, 0.01);
  int dropped = 0, measured = 0;
  for (int k = 0; k < 40000; ++k) {
    Msttr::State x = Msttr::State::Zero();
    x[0] = k;
    sensing.record(k, x);
    Msttr::State seen;
    mcbf::ObstacleView o;
    const bool got = sensing.measure(k, 0.01 * k, seen, o);
    if (k < 5) {
      EXPECT_FALSE(got) << "a measurement 0.05 s old does not exist before t = 0.05 s";
      continue;
    }
    if (!got) {
      ++dropped;
      continue;
    }
    ++measured;
    EXPECT_EQ(seen[0], k - 5);
  }
  EXPECT_NEAR(dropped / 39995.0, 0.25, 0.01);
  EXPECT_GT(measured, 0);
}

TEST(Actuation, DelayShiftsTheCommandByWholeSamples) {
  mcbf::ActuationSpec spec;
  spec.delay = 0.03;
  mcbf::Actuation<Msttr> act(spec, 0.01);
  for (int k = 0; k < 10; ++k) {
    const Msttr::Input u = Msttr::Input::Constant(k);
    const Msttr::Input applied = act.step(k, u);
    EXPECT_EQ(applied[0], k >= 3 ? k - 3 : 0.0);
  }
}

TEST(Actuation, LagIsAFirstOrderResponse) {
  mcbf::ActuationSpec spec;
  spec.lag = 0.2;
  mcbf::Actuation<Msttr> act(spec, 0.01);
  Msttr::Input applied;
  for (int k = 0; k < 20; ++k) applied = act.step(k, Msttr::Input::Constant(1.0));
  // After 20 samples of a unit step (0.2 s = one time constant): 1 − e^(−1).
  EXPECT_NEAR(applied[0], 1.0 - std::exp(-1.0), 1e-12);
}

TEST(Actuation, NoneAppliesTheCommandAtOnce) {
  mcbf::Actuation<Msttr> act(mcbf::ActuationSpec{}, 0.01);
  const Msttr::Input u(0.3, -0.2, 0.1);
  EXPECT_EQ(act.step(0, u), u);
}

}  // namespace
