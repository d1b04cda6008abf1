// The command history: which command a delayed actuator applies when, and the state a command will
// act on (checked against an independent fine integration of the piecewise input).
#include <gtest/gtest.h>

#include <cmath>

#include "mcbf/controller/command_history.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"

namespace {

using mcbf::Msttr;
using History = mcbf::CommandHistory<Msttr, 4>;

Msttr::Input u(double k) { return Msttr::Input(0.1 * k, -0.05 * k, 0.02 * k); }

TEST(CommandHistory, TheCommandInForceUnderADelay) {
  History h;
  for (int k = 0; k < 3; ++k) h.push(0.2 * k, u(k + 1));
  double until = 0.0;
  EXPECT_EQ(h.in_force(0.05, 0.1, &until), Msttr::Input::Zero());  // before the first took effect
  EXPECT_NEAR(until, 0.1, 1e-12);
  EXPECT_EQ(h.in_force(0.1, 0.1, &until), u(1));
  EXPECT_NEAR(until, 0.3, 1e-12);
  EXPECT_EQ(h.in_force(0.35, 0.1), u(2));
  EXPECT_EQ(h.in_force(9.0, 0.1, &until), u(3));
  EXPECT_TRUE(std::isinf(until));
  EXPECT_EQ(h.in_force(0.35, 0.0), u(2));
  // older than everything remembered: the oldest (once the first has been forgotten)
  for (int k = 3; k < 6; ++k) h.push(0.2 * k, u(k + 1));
  EXPECT_EQ(h.in_force(0.0, 0.1), u(3));
}

TEST(CommandHistory, LargestChangeSinceAndBeforeTheFirst) {
  History h;
  h.push(0.0, u(1));
  h.push(0.2, u(3));
  EXPECT_EQ(h.largest_change_since(0.1), (u(3) - u(3)).cwiseAbs());  // only the latest in the window
  EXPECT_EQ(h.largest_change_since(-1.0), u(3).cwiseAbs());          // back to the zero before the first
}

TEST(CommandHistory, PredictionMatchesAFineIntegrationOfThePiecewiseInput) {
  const Msttr model;
  History h;
  for (int k = 0; k < 4; ++k) h.push(0.2 * k, u(k + 1));
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 4.0;
  x[Msttr::kDelta1] = 0.2;
  const double from = 0.55, delay = 0.15, end = 0.6 + delay;
  const Msttr::State predicted = h.predict(model, x, from, end, delay);
  // Independently: 1 ms RK4 steps, the input of issue time ≤ s − delay looked up at each step's middle.
  Msttr::State y = x;
  const int n = static_cast<int>(std::lround((end - from) / 1e-3));
  for (int i = 0; i < n; ++i) {
    const double mid = from + (i + 0.5) * 1e-3;
    const int k = static_cast<int>(std::floor((mid - delay) / 0.2 + 1e-9));
    y = mcbf::rk4_step(model, y, k >= 0 ? u(std::min(k, 3) + 1) : Msttr::Input::Zero(), 1e-3);
  }
  EXPECT_LT((predicted - y).cwiseAbs().maxCoeff(), 1e-9) << (predicted - y).transpose();
  EXPECT_EQ(h.predict(model, x, 1.0, 1.0, delay), x);  // nothing to predict
}

}  // namespace
