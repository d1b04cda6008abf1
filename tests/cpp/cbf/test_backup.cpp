// The backup check: its verdicts against a closed-form stopping distance, the invariance it gives the
// closed loop (no unverified step, no contact, every limit held, with a nominal that drives straight
// at the obstacles), moving obstacles, the settings it refuses, and no heap allocation in filter().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "paper_vehicle.hpp"

namespace {

using mcbf::BackupOutcome;
using mcbf::BackupViolation;
using mcbf::Body;
using mcbf::Msttr;
using mcbf::Obstacle;
using mcbf::ObstacleView;
using mcbf::SafetyStatus;
using mcbf::Ssttr;
using MsttrFilter = mcbf::SafetyFilter<Msttr, 8>;
using SsttrFilter = mcbf::SafetyFilter<Ssttr, 8>;

mcbf::BackupSettings backup_on() {
  mcbf::BackupSettings b;
  b.enabled = true;
  b.period = 0.2;
  b.substep = 0.01;
  return b;
}

// The SSTTR braking straight from v0 = 3 m/s, each period's input held (T = 0.2 s) as the controller
// holds it: a = -a_max until v <= a_max T = 0.2 m/s (14 periods), then a = -v / T, which stops it within
// that period: v0² / (2 a_max) in all, exactly. The check may add allowances (the dips between samples,
// the travel after its stop speed), never subtract.
TEST(BackupCheck, SsttrStopsWithinTheClosedFormBrakingDistance) {
  const Ssttr model{};
  const double a_max = model.params().limits.a_max;
  const double v0 = 3.0, r = 1.0, rho = 0.5;
  const double braking = v0 * v0 / (2 * a_max);
  mcbf::BackupCheck<Ssttr, 4, 4> check(model, backup_on());
  check.add_point(Body::kTractor, 0.0);
  Ssttr::State x = Ssttr::State::Zero();
  x[Ssttr::kV] = v0;
  const Ssttr::Input brake(-a_max, 0.0);  // the first period brakes too
  auto verdict_at = [&](double gap) {
    const Obstacle o{gap + rho + r, 0.0, r};
    const int index = 0;
    const double clearance[4] = {rho, 0, 0, 0};
    check.prepare(&o, &index, 1, clearance);
    return check.verify(x, brake, mcbf::BackupManoeuvre::kHoldSteering);  // straight on: the closed form's
  };
  // Short of the braking distance: a contact; beyond it (by the sampling and stop allowances): verified.
  const mcbf::BackupVerdict near = verdict_at(braking - 0.02);
  EXPECT_EQ(near.violation, BackupViolation::kObstacle);
  EXPECT_EQ(near.obstacle, 0);
  const mcbf::BackupVerdict far = verdict_at(braking + 0.25);
  EXPECT_TRUE(far.safe()) << mcbf::to_string(far.violation) << " at t = " << far.time;
  EXPECT_GE(far.time, v0 / a_max - 1e-9);  // it ran until the vehicle had stopped
}

TEST(BackupCheck, StateLimitsAlongTheTrajectory) {
  const Msttr model{};
  mcbf::BackupCheck<Msttr, 2, 2> check(model, backup_on());
  check.add_limit(Msttr::kDelta1, model.params().limits.delta1_max);
  check.prepare(nullptr, nullptr, 0, nullptr);
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 2.0;
  x[Msttr::kDelta1] = model.params().limits.delta1_max - 0.1;
  // 1.5 rad/s for 0.2 s turns δ1 0.3 rad further: past its limit within the first period.
  const mcbf::BackupVerdict v = check.verify(x, Msttr::Input(0.0, 1.5, 0.0));
  EXPECT_EQ(v.violation, BackupViolation::kStateLimit);
  EXPECT_EQ(v.point, Msttr::kDelta1);
  EXPECT_LT(v.time, 0.2);
  EXPECT_TRUE(check.verify(x, Msttr::Input(0.0, 0.0, 0.0)).safe());
}

TEST(BackupCheck, AMovingObstacleIsMetWhereItWillBe) {
  const Ssttr model{};
  mcbf::BackupCheck<Ssttr, 2, 2> check(model, backup_on());
  check.add_point(Body::kTractor, 0.0);
  Ssttr::State x = Ssttr::State::Zero();
  x[Ssttr::kV] = 2.0;
  const double clearance[4] = {0.5, 0, 0, 0};
  const int index = 0;
  // Braking from 2 m/s the vehicle stops 2 m on, after 2 s. A disc 4.5 m to the side now, crossing the
  // lane 1.5 m ahead at 3 m/s, passes there at t = 1.5 s, while the vehicle is still moving through:
  // rejected. The same disc static: fine.
  const Obstacle crossing{1.5, 4.5, 1.0, 0.0, -3.0};
  check.prepare(&crossing, &index, 1, clearance);
  EXPECT_EQ(check.verify(x, Ssttr::Input(-1.0, 0.0)).violation, BackupViolation::kObstacle);
  const Obstacle parked{1.5, 4.5, 1.0, 0.0, 0.0};
  check.prepare(&parked, &index, 1, clearance);
  EXPECT_TRUE(check.verify(x, Ssttr::Input(-1.0, 0.0)).safe());
}

TEST(BackupCheck, SettingsAreChecked) {
  auto message = [](mcbf::BackupSettings b) -> std::string {
    mcbf::SafetyFilterConfig c = mcbf::default_config(Msttr{});
    c.backup = b;
    try {
      MsttrFilter f(Msttr{}, c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  mcbf::BackupSettings b = backup_on();
  EXPECT_EQ(message(b), "");
  b.substep = 0.5;
  EXPECT_NE(message(b).find("safety_filter.backup.substep = 0.5"), std::string::npos) << message(b);
  b = backup_on();
  b.horizon = -1;
  EXPECT_NE(message(b).find("safety_filter.backup.horizon"), std::string::npos);
}

// The closed loop, nominal input full throttle straight ahead (and, for the MSTTR, steering hard toward
// the obstacle) through a field of discs (or of boxes, walls and triangles), plant = RK4 at the check's sub-step with
// the filter's answer held for its period. Invariance: once one step is verified, every later step is (never
// unverified); no covering point ever comes within its clearance; every state limit holds.
template <class Model, class Filter>
void closed_loop_invariance(const Model& model, mcbf::SafetyFilterConfig config, const typename Model::Input& u_nom,
                            unsigned seed, bool shapes = false, bool check_must_act = true) {
  config.backup = backup_on();
  Filter filter(model, config);
  typename Filter::Result r;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along(12.0, 60.0), side(-4.0, 4.0), radius(0.5, 1.5);
  Obstacle obstacles[6];
  std::uniform_real_distribution<double> turn(-M_PI, M_PI), size(1.0, 5.0);
  for (int k = 0; k < 6; ++k) {
    const double x0 = along(rng), y0 = side(rng);
    if (!shapes) {
      obstacles[k] = Obstacle{x0, y0, radius(rng)};
    } else if (k % 3 == 0) {
      obstacles[k] = Obstacle::box(x0, y0, turn(rng), size(rng), 0.5 * size(rng));
    } else if (k % 3 == 1) {
      const double a = turn(rng), half = size(rng);
      obstacles[k] = Obstacle::segment(x0 - half * std::cos(a), y0 - half * std::sin(a), x0 + half * std::cos(a),
                                       y0 + half * std::sin(a), 0.2);
    } else {
      const double a = turn(rng), r = 0.5 * size(rng);
      const mcbf::Point2<double> corners[3] = {{x0 + r * std::cos(a), y0 + r * std::sin(a)},
                                               {x0 + r * std::cos(a + 2.1), y0 + r * std::sin(a + 2.1)},
                                               {x0 + r * std::cos(a + 4.2), y0 + r * std::sin(a + 4.2)}};
      obstacles[k] = Obstacle::polygon(corners, 3);
    }
  }
  typename Model::State x = Model::State::Zero();
  x[Model::kV] = 3.0;
  typename Model::Input u_last = Model::Input::Zero();
  const typename Model::State smax = model.state_max();
  int verified = 0, unverified_after = 0, backup_steps = 0;
  double least = 1e9;
  for (int step = 0; step < 120; ++step) {
    filter.filter(x, ObstacleView{obstacles, 6}, u_nom, r, &u_last);
    ASSERT_NE(r.status, SafetyStatus::kQpFailure);
    ASSERT_LE(r.backup_checks, 2) << "at step " << step;  // the committed plan bounds the work
    if (r.backup == BackupOutcome::kUnverified && verified > 0) ++unverified_after;
    if (r.backup != BackupOutcome::kUnverified) ++verified;
    if (r.status == SafetyStatus::kBackup) ++backup_steps;
    const typename Model::Input w_max = model.affine_input_max();
    for (int l = 0; l < Model::kNu; ++l) ASSERT_LE(std::abs(r.w_safe[l]), w_max[l] * (1 + 1e-12));
    u_last = r.u_safe;
    for (int i = 0; i < 20; ++i) {
      x = mcbf::rk4_step(model, x, r.u_safe, 0.01);
      for (int k = 0; k < Model::kNx; ++k)
        if (std::isfinite(smax[k]))
          ASSERT_LE(std::abs(x[k]), smax[k] * (1 + 1e-9)) << Model::state_name(k) << " at step " << step;
      for (int p = 0; p < static_cast<int>(config.points.size()); ++p) {
        const auto pt = model.template body_point<double>(x, config.points[p].body, config.points[p].offset);
        for (const Obstacle& o : obstacles)
          least = std::min(least, mcbf::signed_distance(o, pt) - config.points[p].clearance);
      }
    }
  }
  EXPECT_GT(verified, 0);
  EXPECT_EQ(unverified_after, 0);
  EXPECT_GE(least, -1e-9);
  // The nominal drives into the field: the check must have acted (where the barriers alone do not hold
  // the vehicle back).
  if (check_must_act) EXPECT_GT(backup_steps, 0);
}

TEST(BackupCheck, ClosedLoopInvarianceMsttr) {
  for (unsigned seed = 1; seed <= 2; ++seed)
    closed_loop_invariance<Msttr, MsttrFilter>(Msttr{}, mcbf::default_config(Msttr{}), Msttr::Input(2.5, 0.3, -0.2),
                                               seed);
}

// The SSTTR's default discs: its barriers alone keep this field clear, and the check need not act; the
// paper's larger discs (on boxes they cover) leave its rows infeasible, and the check must act.
TEST(BackupCheck, ClosedLoopInvarianceSsttr) {
  for (unsigned seed = 1; seed <= 2; ++seed) {
    closed_loop_invariance<Ssttr, SsttrFilter>(Ssttr{}, mcbf::default_config(Ssttr{}), Ssttr::Input(1.0, 0.1), seed,
                                               false, false);
    const Ssttr paper = mcbf::test::paper_ssttr();
    closed_loop_invariance<Ssttr, SsttrFilter>(paper, mcbf::paper_config(paper), Ssttr::Input(1.0, 0.1), seed);
  }
}

// The same among boxes, walls and triangles: the check measures them exactly, and the loop stays off them.
TEST(BackupCheck, ClosedLoopInvarianceAmongShapes) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    closed_loop_invariance<Msttr, MsttrFilter>(Msttr{}, mcbf::default_config(Msttr{}), Msttr::Input(2.5, 0.3, -0.2),
                                               seed, true);
    closed_loop_invariance<Ssttr, SsttrFilter>(Ssttr{}, mcbf::default_config(Ssttr{}), Ssttr::Input(1.0, 0.1), seed,
                                               true, false);
    const Ssttr paper = mcbf::test::paper_ssttr();
    closed_loop_invariance<Ssttr, SsttrFilter>(paper, mcbf::paper_config(paper), Ssttr::Input(1.0, 0.1), seed, true);
  }
}

TEST(BackupCheck, FilterWithTheCheckAllocatesNothing) {
  mcbf::SafetyFilterConfig c = mcbf::default_config(Msttr{});
  c.backup = backup_on();
  MsttrFilter f(Msttr{}, c);
  MsttrFilter::Result r;
  Obstacle obstacles[8];
  for (int k = 0; k < 8; ++k) obstacles[k] = Obstacle{8.0 + 3 * k, (k % 3 - 1) * 2.5, 1, 0.1, 0};
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 4.0;
  mcbf::test::AllocationCounter counter;
  for (int n = 0; n <= 8; ++n) f.filter(x, ObstacleView{obstacles, n}, Msttr::Input(2.5, 0.0, 0.0), r);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_NE(r.backup, BackupOutcome::kOff);
}

}  // namespace
