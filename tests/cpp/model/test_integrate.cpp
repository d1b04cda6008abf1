// RK4 with a held input: fourth-order convergence, exact handling of the last partial step,
// statuses instead of garbage on bad arguments, and no heap allocation.

#include "allocation_counter.hpp"  // first: it replaces the global allocator for this executable

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

using mcbf::Body;
using mcbf::IntegrateStatus;
using mcbf::Msttr;
using mcbf::Point2;
using mcbf::rk4_step;
using mcbf::rk4_step_held_steering;
using mcbf::Ssttr;

// A curving manoeuvre: moving, accelerating, both steering angles and the articulation non-zero.
Msttr::State curving_state() {
  Msttr::State x;
  x << 1.0, -2.0, 4.0, 0.3, 0.4, 0.2, 0.3, -0.2;
  return x;
}
const Msttr::Input kCurvingInput(0.5, -0.2, 0.1);

Msttr::State integrate_or_die(const Msttr& model, const Msttr::State& x, const Msttr::Input& u, double duration,
                              double substep) {
  Msttr::State out = Msttr::State::Constant(std::nan(""));
  EXPECT_EQ(mcbf::integrate(model, x, u, duration, substep, out), IntegrateStatus::kOk);
  return out;
}

TEST(Integrate, Rk4IsFourthOrder) {
  const Msttr model;
  const double duration = 4.0;
  const Msttr::State reference = integrate_or_die(model, curving_state(), kCurvingInput, duration, 1e-3);
  double previous = 0.0;
  for (double h : {0.2, 0.1, 0.05}) {
    const double error = (integrate_or_die(model, curving_state(), kCurvingInput, duration, h) - reference).norm();
    if (previous > 0.0) {
      const double ratio = previous / error;
      EXPECT_GT(ratio, 14.0) << "h = " << h;
      EXPECT_LT(ratio, 18.0) << "h = " << h;
    }
    previous = error;
  }
}

TEST(Integrate, LastPartialStepIsExact) {
  const Msttr model;
  const Msttr::State x0 = curving_state();
  // 0.23 s in steps of 0.05: four full steps and one of 0.03.
  Msttr::State manual = x0;
  for (int i = 0; i < 4; ++i) manual = mcbf::rk4_step(model, manual, kCurvingInput, 0.05);
  manual = mcbf::rk4_step(model, manual, kCurvingInput, 0.23 - 4 * 0.05);
  Msttr::State out;
  int steps = 0;
  ASSERT_EQ(mcbf::integrate(model, x0, kCurvingInput, 0.23, 0.05, out, mcbf::kDefaultMaxSubsteps, &steps),
            IntegrateStatus::kOk);
  EXPECT_EQ(steps, 5);
  EXPECT_LT((out - manual).norm(), 1e-13);
}

TEST(Integrate, WholeNumberOfStepsTakesNoSliver) {
  // 0.3 / 0.1 is 2.9999999999999996 in doubles: three steps, not three and a sliver of 1e-17 s.
  EXPECT_EQ(mcbf::substep_count(0.3, 0.1), 3);
  EXPECT_EQ(mcbf::substep_count(0.2, 0.05), 4);
  EXPECT_EQ(mcbf::substep_count(0.21, 0.05), 5);
  EXPECT_EQ(mcbf::substep_count(0.01, 0.05), 1);
  EXPECT_EQ(mcbf::substep_count(0.0, 0.05), 0);
  EXPECT_EQ(mcbf::substep_count(1.0, 1e-6, 1000), -1);
}

TEST(Integrate, ZeroDurationIsTheIdentity) {
  const Ssttr model;
  Ssttr::State x;
  x << 1, 2, 3, 0.4, 0.1;
  Ssttr::State out = Ssttr::State::Zero();
  ASSERT_EQ(mcbf::integrate(model, x, Ssttr::Input(0.5, 0.2), 0.0, 0.05, out), IntegrateStatus::kOk);
  EXPECT_EQ(out, x);
}

TEST(Integrate, OutputMayAliasTheInput) {
  const Msttr model;
  Msttr::State x = curving_state();
  const Msttr::State expected = integrate_or_die(model, x, kCurvingInput, 0.2, 0.05);
  ASSERT_EQ(mcbf::integrate(model, x, kCurvingInput, 0.2, 0.05, x), IntegrateStatus::kOk);
  EXPECT_EQ(x, expected);
}

TEST(Integrate, StraightLineIsExact) {
  // Constant jerk, no steering: x1(t) = x0 + v t + a t²/2 + J t³/6 is a cubic, which RK4 integrates
  // exactly (to rounding) — an analytic check independent of the step size.
  const Msttr model;
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 2.0;
  x[Msttr::kA] = 0.5;
  const double t = 3.0, jerk = 0.2;
  const Msttr::State out = integrate_or_die(model, x, Msttr::Input(jerk, 0.0, 0.0), t, 0.7);
  EXPECT_NEAR(out[Msttr::kX1], 2.0 * t + 0.5 * t * t / 2 + jerk * t * t * t / 6, 1e-12);
  EXPECT_NEAR(out[Msttr::kV], 2.0 + 0.5 * t + jerk * t * t / 2, 1e-12);
  EXPECT_NEAR(out[Msttr::kY1], 0.0, 1e-15);
}

TEST(Integrate, BadArgumentsGiveAStatusAndLeaveTheOutputAlone) {
  const Msttr model;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Msttr::State sentinel = Msttr::State::Constant(42.0);
  auto run = [&](const Msttr::State& x, const Msttr::Input& u, double duration, double substep) {
    Msttr::State out = sentinel;
    const IntegrateStatus s = mcbf::integrate(model, x, u, duration, substep, out);
    EXPECT_EQ(out, sentinel) << mcbf::to_string(s);
    return s;
  };
  Msttr::State bad_x = curving_state();
  bad_x[Msttr::kPsi] = nan;
  EXPECT_EQ(run(bad_x, kCurvingInput, 0.2, 0.05), IntegrateStatus::kNonFiniteState);
  bad_x[Msttr::kPsi] = inf;
  EXPECT_EQ(run(bad_x, kCurvingInput, 0.2, 0.05), IntegrateStatus::kNonFiniteState);
  Msttr::Input bad_u = kCurvingInput;
  bad_u[Msttr::kOmega2] = -inf;
  EXPECT_EQ(run(curving_state(), bad_u, 0.2, 0.05), IntegrateStatus::kNonFiniteInput);
  EXPECT_EQ(run(curving_state(), kCurvingInput, -0.1, 0.05), IntegrateStatus::kInvalidDuration);
  EXPECT_EQ(run(curving_state(), kCurvingInput, nan, 0.05), IntegrateStatus::kInvalidDuration);
  EXPECT_EQ(run(curving_state(), kCurvingInput, 0.2, 0.0), IntegrateStatus::kInvalidSubstep);
  EXPECT_EQ(run(curving_state(), kCurvingInput, 0.2, inf), IntegrateStatus::kInvalidSubstep);
  EXPECT_EQ(run(curving_state(), kCurvingInput, 1e9, 1e-3), IntegrateStatus::kTooManySubsteps);
  // Finite but overflowing: v + a dt leaves the doubles.
  Msttr::State huge = curving_state();
  huge[Msttr::kV] = 1e308;
  huge[Msttr::kA] = 1e308;
  EXPECT_EQ(run(huge, kCurvingInput, 10.0, 1.0), IntegrateStatus::kNonFiniteResult);

  Msttr::State out = sentinel;
  EXPECT_EQ(mcbf::rk4_step(model, bad_x, kCurvingInput, 0.1, out), IntegrateStatus::kNonFiniteState);
  EXPECT_EQ(mcbf::rk4_step(model, curving_state(), bad_u, 0.1, out), IntegrateStatus::kNonFiniteInput);
  EXPECT_EQ(mcbf::rk4_step(model, curving_state(), kCurvingInput, -0.1, out), IntegrateStatus::kInvalidDuration);
  EXPECT_EQ(out, sentinel);
  EXPECT_EQ(mcbf::rk4_step(model, curving_state(), kCurvingInput, 0.1, out), IntegrateStatus::kOk);
  EXPECT_EQ(out, mcbf::rk4_step(model, curving_state(), kCurvingInput, 0.1));
}

// The backup check's fast paths are the plain ones, bit for bit: rk4_step with the steering's
// factors taken once where the input holds the steering, and the covering points from one frame
// per state. Random states and inputs over the whole range of each model.
template <class Model>
void expect_fast_paths_equal_plain_ones(const Model& model, typename Model::Input u) {
  std::srand(7);
  const auto uniform = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  for (int trial = 0; trial < 500; ++trial) {
    typename Model::State x;
    for (int i = 0; i < Model::kNx; ++i) x[i] = 0.9 * uniform();
    x[Model::kX1] = 50.0 * uniform();
    x[Model::kY1] = 50.0 * uniform();
    x[Model::kTheta] = 4.0 * uniform();
    x[Model::kV] = 5.0 * uniform();
    ASSERT_TRUE(Model::holds_steering(u));
    typename Model::State plain = x, fast = x;
    const typename Model::Steering s = model.steering(x, u);
    for (int k = 0; k < 20; ++k) {  // one period of sub-steps, the factors taken at its start
      plain = rk4_step(model, plain, u, 0.01);
      fast = rk4_step_held_steering(model, fast, u, 0.01, s);
    }
    for (int i = 0; i < Model::kNx; ++i) ASSERT_EQ(plain[i], fast[i]) << "state " << i << ", trial " << trial;
    const auto f = model.frames(x);
    for (Body b : {Body::kTractor, Body::kTrailer})
      for (double offset : {0.0, 1.7, -3.2}) {
        const Point2<double> p = model.template body_point<double>(x, b, offset), q = Model::frame_point(f, b, offset);
        ASSERT_EQ(p.x, q.x);
        ASSERT_EQ(p.y, q.y);
      }
  }
}

TEST(Integrate, HeldSteeringAndFramesAreThePlainComputationBitForBit) {
  expect_fast_paths_equal_plain_ones(Msttr(), Msttr::Input(-0.8, 0.0, 0.0));
  expect_fast_paths_equal_plain_ones(Ssttr(), Ssttr::Input(-0.8, 0.3));
  EXPECT_FALSE(Msttr::holds_steering(Msttr::Input(0.0, 0.1, 0.0)));
  EXPECT_FALSE(Msttr::holds_steering(Msttr::Input(0.0, 0.0, -0.1)));
}

TEST(Integrate, AllocatesNothing) {
  const Msttr msttr;
  const Ssttr ssttr;
  Msttr::State xm = curving_state(), outm;
  Ssttr::State xs, outs;
  xs << 1, 2, 3, 0.4, 0.1;
  mcbf::test::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) {
    xm = mcbf::rk4_step(msttr, xm, kCurvingInput, 0.05);
    (void)mcbf::integrate(msttr, xm, kCurvingInput, 0.23, 0.05, outm);
    (void)mcbf::rk4_step(ssttr, xs, Ssttr::Input(0.1, 0.2), 0.05, outs);
    (void)mcbf::integrate(ssttr, xs, Ssttr::Input(0.1, 0.2), 0.2, 0.01, outs);
  }
  const std::size_t n = counter.count();
  EXPECT_EQ(n, 0u);
}

// The counter must be able to fail: a heap allocation (operator new, and Eigen's malloc where
// malloc is counted) is seen.
TEST(Integrate, AllocationCounterSeesAllocations) {
  mcbf::test::AllocationCounter counter;
  // Through a volatile pointer: the compiler may elide a new/delete pair it can see through (C++14).
  static int* volatile sink = nullptr;
  sink = new int(3);
  delete sink;
  EXPECT_GE(counter.count(), 1u);
  if (mcbf::test::counts_malloc()) {
    counter.reset();
    Eigen::MatrixXd m(5, 5);
    m.setZero();
    EXPECT_GE(counter.count(), 1u);
  }
}

}  // namespace
