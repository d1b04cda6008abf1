// The committed plan: kept exactly while the world is the one it was verified in, within the tube the
// declared uncertainty allows and no farther; at rest among static obstacles for ever, among moving ones
// not; and in the filter, the plan's next input applied (kCommitted, a guarantee) where no candidate is
// verified, with at most two trajectories integrated.
#include <gtest/gtest.h>

#include <cmath>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/committed_plan.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"

namespace {

using mcbf::BackupManoeuvre;
using mcbf::BackupOutcome;
using mcbf::Body;
using mcbf::Msttr;
using mcbf::Obstacle;
using Plan = mcbf::CommittedPlan<Msttr, 4>;

mcbf::BackupSettings settings() {
  mcbf::BackupSettings b;
  b.period = 0.2;
  b.substep = 0.01;
  return b;
}

// A plan verified from 2 m/s straight on, braking, with a disc well ahead and one to the side.
struct Fixture {
  Msttr model{};
  mcbf::BackupCheck<Msttr, 2, 4> check{model, settings()};
  Obstacle obstacles[2] = {Obstacle{40.0, 0.0, 1.0}, Obstacle{10.0, 6.0, 1.0}};
  int index[2] = {0, 1};
  Plan plan;
  Msttr::State x0 = Msttr::State::Zero();
  Msttr::Input brake{-2.5, 0.0, 0.0};
  mcbf::BackupVerdict verdict;

  Fixture() {
    check.add_point(Body::kTractor, 0.0);
    const double clearance[8] = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
    check.prepare(obstacles, index, 2, clearance);
    x0[Msttr::kV] = 2.0;
    verdict = check.verify(x0, brake, BackupManoeuvre::kHoldSteering, plan.record(), Plan::kCapacity);
    plan.commit(verdict.periods + 1, verdict.safe(), verdict.manoeuvre, obstacles, index, 2);
  }
  // The state the plan passes one period on: the input held for a period from x0, integrated as the check does.
  Msttr::State one_period_on() const {
    Msttr::State x = x0;
    for (int i = 0; i < 20; ++i) x = mcbf::rk4_step(model, x, brake, 0.01);
    return x;
  }
};

TEST(CommittedPlan, HoldsExactlyWhereTheVerifiedTrajectoryGoes) {
  Fixture f;
  ASSERT_TRUE(f.verdict.safe());
  ASSERT_TRUE(f.plan.valid());
  f.plan.advance();
  const mcbf::DeclaredUncertainty exact{};
  const Msttr::State x1 = f.one_period_on();
  EXPECT_TRUE(f.plan.holds(f.model, x1, f.obstacles, f.index, 2, exact, 0.2));
  // One millimetre off in an exact world: not the plan's world.
  Msttr::State off = x1;
  off[Msttr::kY1] += 1e-3;
  EXPECT_FALSE(f.plan.holds(f.model, off, f.obstacles, f.index, 2, exact, 0.2));
  // A speed the plan did not have.
  off = x1;
  off[Msttr::kV] += 1e-3;
  EXPECT_FALSE(f.plan.holds(f.model, off, f.obstacles, f.index, 2, exact, 0.2));
}

// A declared command delay d: the truth takes up each input anywhere within d of when the plan takes
// it up (at the delay's end). A truth that switched from the input before to the plan's input d early,
// turning and speeding up (the worst kind of switch: every input across its range), is still in the
// plan's tube; in an exact world it is not, and twice the drift is not either.
TEST(CommittedPlan, TheTubeCoversAnInputSwitchWithinTheDeclaredDelay) {
  const Msttr model{};
  mcbf::BackupCheck<Msttr, 2, 4> check{model, settings()};
  check.add_point(Body::kTractor, 0.0);
  check.prepare(nullptr, nullptr, 0, nullptr);
  Msttr::State x0 = Msttr::State::Zero();
  x0[Msttr::kV] = 3.0;
  x0[Msttr::kDelta1] = 0.2;
  const Msttr::Input before{-2.5, -1.5, -0.5}, w{2.5, 1.5, 0.5};
  const double d = 0.04;
  Plan plan;
  const mcbf::BackupVerdict v = check.verify(x0, w, BackupManoeuvre::kHoldSteering, plan.record(), Plan::kCapacity);
  ASSERT_TRUE(v.safe());
  plan.commit(v.periods + 1, v.safe(), v.manoeuvre, nullptr, nullptr, 0);
  plan.advance();
  // The plan's x0 is the state at the delay's end with `before` held until then; the truth went over
  // to w d earlier: from the state d before, w for d + one period (the plan: before for d, then w).
  Msttr::State back = x0;
  for (int i = 0; i < 4; ++i) back = mcbf::rk4_step(model, back, before, -0.01);
  Msttr::State truth = back;
  for (int i = 0; i < 24; ++i) truth = mcbf::rk4_step(model, truth, w, 0.01);
  mcbf::DeclaredUncertainty delayed{};
  delayed.delay = d;
  EXPECT_TRUE(plan.holds(model, truth, nullptr, nullptr, 0, delayed, 0.2));
  EXPECT_FALSE(plan.holds(model, truth, nullptr, nullptr, 0, mcbf::DeclaredUncertainty{}, 0.2));
  Msttr::State farther = truth;
  farther[Msttr::kDelta1] += 2.0 * (truth[Msttr::kDelta1] - plan.record()[1][Msttr::kDelta1]);
  EXPECT_FALSE(plan.holds(model, farther, nullptr, nullptr, 0, delayed, 0.2)) << "the tube is not unbounded";
}

TEST(CommittedPlan, TheTubeIsTwiceTheDeclaredBounds) {
  Fixture f;
  f.plan.advance();
  mcbf::DeclaredUncertainty u{};
  u.position = 0.1;
  u.speed = 0.1;
  const Msttr::State x1 = f.one_period_on();
  Msttr::State x = x1;
  x[Msttr::kX1] += 0.19;
  x[Msttr::kV] -= 0.19;
  EXPECT_TRUE(f.plan.holds(f.model, x, f.obstacles, f.index, 2, u, 0.2));
  x[Msttr::kX1] += 0.02;  // 0.21 m: no two estimates within 0.1 m of one truth are that far apart
  EXPECT_FALSE(f.plan.holds(f.model, x, f.obstacles, f.index, 2, u, 0.2));
  x = x1;
  x[Msttr::kV] += 0.21;
  EXPECT_FALSE(f.plan.holds(f.model, x, f.obstacles, f.index, 2, u, 0.2));
}

TEST(CommittedPlan, EndsWhenAnObstacleMovesAppearsOrChangesVelocity) {
  Fixture f;
  f.plan.advance();
  const mcbf::DeclaredUncertainty exact{};
  const Msttr::State x1 = f.one_period_on();
  Obstacle moved[2] = {f.obstacles[0], f.obstacles[1]};
  moved[0].x -= 0.01;
  EXPECT_FALSE(f.plan.holds(f.model, x1, moved, f.index, 2, exact, 0.2));
  moved[0] = f.obstacles[0];
  moved[1].vx = 0.5;
  EXPECT_FALSE(f.plan.holds(f.model, x1, moved, f.index, 2, exact, 0.2));
  EXPECT_FALSE(f.plan.holds(f.model, x1, f.obstacles, f.index, 1, exact, 0.2));  // one fewer
  moved[1] = f.obstacles[1];
  moved[1].position_error = 0.2;  // declared anew: not the plan's obstacle any more
  EXPECT_FALSE(f.plan.holds(f.model, x1, moved, f.index, 2, exact, 0.2));
  mcbf::DeclaredUncertainty noisy{};
  noisy.obstacle_position = 0.1;
  moved[1] = f.obstacles[1];
  moved[0].x = f.obstacles[0].x + 0.15;  // within twice the declared error
  EXPECT_TRUE(f.plan.holds(f.model, x1, moved, f.index, 2, noisy, 0.2));
}

TEST(CommittedPlan, AStoppedPlanHoldsAtRestAmongStaticObstaclesOnly) {
  Fixture f;
  ASSERT_TRUE(f.verdict.safe());
  // Drive the plan to its end by its own manoeuvre, then far beyond: at rest it still holds.
  Msttr::State x = f.x0;
  Msttr::Input u = f.brake;
  for (int k = 0; k < f.verdict.periods + 50; ++k) {
    for (int i = 0; i < 20; ++i) x = mcbf::rk4_step(f.model, x, u, 0.01);
    f.plan.advance();
    u = mcbf::backup_input(f.model, x, u, BackupManoeuvre::kHoldSteering, 0.2);
  }
  EXPECT_LT(std::abs(x[Msttr::kV]), 0.05);
  EXPECT_TRUE(f.plan.holds(f.model, x, f.obstacles, f.index, 2, mcbf::DeclaredUncertainty{}, 0.2));
  // Rolled on by a metre: not at the plan's rest.
  Msttr::State rolled = x;
  rolled[Msttr::kX1] += 1.0;
  EXPECT_FALSE(f.plan.holds(f.model, rolled, f.obstacles, f.index, 2, mcbf::DeclaredUncertainty{}, 0.2));

  // The same plan against a moving obstacle: once stopped, the plan does not speak for it.
  Fixture g;
  g.obstacles[1] = Obstacle{30.0, 6.0, 1.0, 0.0, -0.1};
  const double clearance[8] = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  g.check.prepare(g.obstacles, g.index, 2, clearance);
  g.verdict = g.check.verify(g.x0, g.brake, BackupManoeuvre::kHoldSteering, g.plan.record(), Plan::kCapacity);
  ASSERT_TRUE(g.verdict.safe());
  g.plan.commit(g.verdict.periods + 1, true, g.verdict.manoeuvre, g.obstacles, g.index, 2);
  for (int k = 0; k < g.verdict.periods + 5; ++k) g.plan.advance();
  Obstacle now[2] = {g.obstacles[0], g.obstacles[1].advanced(0.2 * g.plan.age())};
  EXPECT_FALSE(g.plan.holds(g.model, x, now, g.index, 2, mcbf::DeclaredUncertainty{}, 0.2));
}

// In the filter: a nominal that drives at a wall of discs. Wherever the answer is not verified, the
// plan's next input is what is applied (kCommitted counts as a guarantee), never more than two
// trajectories are integrated, and after the first verified step nothing is relaxed.
TEST(CommittedPlan, TheFilterFallsBackOnThePlanWithBoundedWork) {
  const Msttr model{};
  mcbf::SafetyFilterConfig config = mcbf::default_config(model);
  config.backup = settings();
  mcbf::SafetyFilter<Msttr, 8> filter(model, config);
  mcbf::SafetyFilter<Msttr, 8>::Result r;
  Obstacle wall[5];
  for (int k = 0; k < 5; ++k) wall[k] = Obstacle{25.0, -4.0 + 2.0 * k, 1.0};
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 3.0;
  Msttr::Input u_last = Msttr::Input::Zero();
  const Msttr::Input u_nom(2.5, 0.0, 0.0);
  int committed = 0, relaxed = 0, max_checks = 0;
  for (int step = 0; step < 150; ++step) {
    filter.filter(x, mcbf::ObstacleView{wall, 5}, u_nom, r, &u_last);
    max_checks = std::max(max_checks, r.backup_checks);
    if (r.backup == BackupOutcome::kCommitted) {
      ++committed;
      EXPECT_TRUE(r.guarantee_holds());
      EXPECT_GT(r.backup_plan_age, 0);
    }
    if (r.status == mcbf::SafetyStatus::kRelaxed) ++relaxed;
    u_last = r.u_safe;
    for (int i = 0; i < 20; ++i) x = mcbf::rk4_step(model, x, r.u_safe, 0.01);
  }
  EXPECT_GT(committed, 0);
  EXPECT_EQ(relaxed, 0);
  EXPECT_LE(max_checks, 2);
  EXPECT_LT(x[Msttr::kX1], 25.0 - 1.0);  // held short of the wall
  EXPECT_LT(std::abs(x[Msttr::kV]), 0.05);
}

// With no plan to fall back on (a fresh filter), an answer the held turn folds past ψ_max must fall
// back on straightening where that verifies, not relax: over a grid of turns at 4 m/s, every state
// whose answer was rejected for a state limit and whose straightening verifies (checked here with a
// check of the test's own) is answered by straightening, at most two trajectories integrated.
TEST(CommittedPlan, WithNoPlanAFoldedAnswerFallsBackOnTheOtherManoeuvre) {
  const Msttr model{};
  const auto& l = model.params().limits;
  mcbf::SafetyFilterConfig config = mcbf::default_config(model);
  config.backup = settings();
  mcbf::BackupCheck<Msttr, 2, 4> own{model, settings()};
  own.add_limit(Msttr::kV, l.v_max);
  own.add_limit(Msttr::kA, l.a_max);
  own.add_limit(Msttr::kPsi, l.psi_max);
  own.add_limit(Msttr::kDelta1, l.delta1_max);
  own.add_limit(Msttr::kDelta2, l.delta2_max);
  own.prepare(nullptr, nullptr, 0, nullptr);
  int folded = 0;
  for (double psi = 0.30; psi < 0.76; psi += 0.05)
    for (double d1 = 0.3; d1 < 0.75; d1 += 0.1) {
      mcbf::SafetyFilter<Msttr, 8> filter(model, config);
      mcbf::SafetyFilter<Msttr, 8>::Result r;
      Msttr::State x = Msttr::State::Zero();
      x[Msttr::kV] = 4.0;
      x[Msttr::kDelta1] = d1;
      x[Msttr::kPsi] = psi;
      const Msttr::Input u_last = Msttr::Input::Zero();
      filter.filter(x, mcbf::ObstacleView{nullptr, 0}, Msttr::Input(0.0, 1.5, 0.0), r, &u_last);
      EXPECT_LE(r.backup_checks, 2);
      if (r.backup == BackupOutcome::kAnswer || r.backup_rejected.violation != mcbf::BackupViolation::kStateLimit)
        continue;
      const Msttr::Input straighten = mcbf::backup_input(model, x, u_last, BackupManoeuvre::kStraighten, 0.2);
      if (!own.verify(x, straighten, BackupManoeuvre::kStraighten).safe()) continue;
      ++folded;
      EXPECT_NE(r.status, mcbf::SafetyStatus::kRelaxed) << "psi " << psi << ", delta1 " << d1;
      EXPECT_EQ(r.backup, BackupOutcome::kManoeuvre) << "psi " << psi << ", delta1 " << d1;
      EXPECT_EQ(r.backup_manoeuvre, BackupManoeuvre::kStraighten) << "psi " << psi << ", delta1 " << d1;
    }
  EXPECT_GT(folded, 0) << "no state of the grid folds the answer with straightening verified";
}

}  // namespace
