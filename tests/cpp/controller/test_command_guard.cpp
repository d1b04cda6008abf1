// The command guard (controller/command_guard.hpp), the vehicle's side of a command:
// - the command's input until it lapses, then its stop recomputed on the period grid from the lapse;
//   an overtaken command ignored, a newer one ending the stop;
// - the stop it drives after a lapse is the trajectory the backup check integrated for that command
//   (the check's own record of the period ends), for both manoeuvres and both models;
// - turn90 with the controller silenced at many moments: the guarded vehicle stops along its verified
//   stop without touching an obstacle, at v >= 0; the same silences with the last command kept
//   touch obstacles (so the check of contact can fail).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/controller/command_guard.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/scenario/search.hpp"
#include "mcbf/sim/plant.hpp"

namespace mcbf {
namespace {

constexpr double kPeriod = 0.2, kSubstep = 0.01;
constexpr int64_t kPeriodUs = 200000, kSubstepUs = 10000;

template <class Model>
GuardedCommand<Model> command(const typename Model::Input& u, int64_t valid_until, BackupManoeuvre stop) {
  GuardedCommand<Model> c;
  c.u = u;
  c.valid_until = valid_until;
  c.stop = stop;
  c.period = kPeriod;
  return c;
}

TEST(CommandGuard, AppliesTheCommandUntilItLapsesThenItsStopOnThePeriodGrid) {
  const Msttr model{};
  CommandGuard<Msttr> guard(model);
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 3.0;
  EXPECT_EQ(guard.input(0, x), Msttr::Input::Zero()) << "nothing before the first command";
  const Msttr::Input u(0.5, 0.1, -0.05);
  ASSERT_TRUE(guard.receive(command<Msttr>(u, 200000, BackupManoeuvre::kStraighten)));
  EXPECT_EQ(guard.input(100000, x), u);
  EXPECT_EQ(guard.input(199999, x), u) << "valid before valid_until";
  EXPECT_FALSE(guard.stopping());
  // Lapsed: the stop's input from the state at the first call after the lapse ...
  x[Msttr::kDelta1] = 0.3;
  const Msttr::Input first = guard.input(250000, x);
  EXPECT_TRUE(guard.stopping());
  EXPECT_EQ(first, backup_input(model, x, u, BackupManoeuvre::kStraighten, kPeriod));
  EXPECT_LT(first[Msttr::kJerk], 0.0) << "it brakes";
  EXPECT_LT(first[Msttr::kOmega1], 0.0) << "and straightens";
  // ... held until the grid's next instant (lapse + one period = 400000), whatever the state does.
  Msttr::State y = x;
  y[Msttr::kV] = 1.0;
  y[Msttr::kDelta1] = -0.2;
  EXPECT_EQ(guard.input(399999, y), first);
  const Msttr::Input second = guard.input(400000, y);
  EXPECT_EQ(second, backup_input(model, y, first, BackupManoeuvre::kStraighten, kPeriod));
  // Missed instants are skipped: the next is 800000 after a call at 650000.
  const Msttr::Input third = guard.input(650000, x);
  EXPECT_EQ(guard.input(799999, y), third);
  EXPECT_NE(guard.input(800000, y), third);
  // A command overtaken on the way (lapsing before the one held) is ignored; a newer one ends the stop.
  EXPECT_FALSE(guard.receive(command<Msttr>(Msttr::Input(1, 0, 0), 150000, BackupManoeuvre::kHoldSteering)));
  EXPECT_TRUE(guard.stopping());
  const Msttr::Input v(-0.5, 0.0, 0.0);
  ASSERT_TRUE(guard.receive(command<Msttr>(v, 1000000, BackupManoeuvre::kHoldSteering)));
  EXPECT_FALSE(guard.stopping());
  EXPECT_EQ(guard.input(900000, x), v);
}

/// Drives the plant under the guard from x0 after `u` lapses at one period, for `seconds`; the state at
/// each period end (from t = 0), and the least speed seen.
template <class Model>
std::vector<typename Model::State> guarded_stop(const Model& model, const typename Model::State& x0,
                                                const typename Model::Input& u, BackupManoeuvre stop, double seconds,
                                                double& least_speed) {
  CommandGuard<Model> guard(model);
  guard.receive(command<Model>(u, kPeriodUs, stop));
  Plant<Model> plant(model, x0, kSubstep);
  std::vector<typename Model::State> ends{x0};
  least_speed = x0[Model::kV];
  const int n = static_cast<int>(std::lround(seconds / kSubstep));
  for (int k = 0; k < n; ++k) {
    plant.apply(guard.input(k * kSubstepUs, plant.state()));
    EXPECT_TRUE(plant.advance());
    least_speed = std::min(least_speed, plant.state()[Model::kV]);
    if ((k + 1) % static_cast<int>(kPeriodUs / kSubstepUs) == 0) ends.push_back(plant.state());
  }
  return ends;
}

template <class Model>
void expect_the_checked_trajectory(const Model& model, const typename Model::State& x0, const typename Model::Input& u,
                                   BackupManoeuvre stop) {
  BackupSettings settings;
  settings.enabled = true;
  settings.period = kPeriod;
  settings.substep = kSubstep;
  BackupCheck<Model, 2, 2> check(model, settings);
  check.prepare(nullptr, nullptr, 0, nullptr);
  std::vector<typename Model::State> record(129);
  const BackupVerdict v = check.verify(x0, u, stop, record.data(), 128);
  ASSERT_TRUE(v.safe()) << to_string(v.violation);
  ASSERT_GT(v.periods, 5);
  double least_speed = 0.0;
  const auto ends = guarded_stop(model, x0, u, stop, kPeriod * (v.periods + 10), least_speed);
  for (int j = 0; j <= v.periods; ++j)
    EXPECT_LT((ends[j] - record[j]).cwiseAbs().maxCoeff(), 1e-9) << to_string(stop) << ", period end " << j;
  EXPECT_GE(least_speed, -1e-9) << "never reverses";
  EXPECT_LT(std::abs(ends.back()[Model::kV]), 1e-9) << "at rest, and held there";
}

TEST(CommandGuard, ItsStopIsTheTrajectoryTheBackupCheckVerified) {
  const Msttr msttr{};
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 3.0;
  x[Msttr::kA] = 0.4;
  x[Msttr::kDelta1] = 0.25;
  x[Msttr::kDelta2] = -0.1;
  x[Msttr::kPsi] = 0.2;
  const Msttr::Input u(0.5, 0.2, 0.05);
  expect_the_checked_trajectory(msttr, x, u, BackupManoeuvre::kHoldSteering);
  expect_the_checked_trajectory(msttr, x, u, BackupManoeuvre::kStraighten);
  const Ssttr ssttr{};
  Ssttr::State s = Ssttr::State::Zero();
  s[Ssttr::kV] = 3.0;
  s[Ssttr::kPsi] = 0.2;
  const Ssttr::Input w(0.3, 0.25);
  expect_the_checked_trajectory(ssttr, s, w, BackupManoeuvre::kHoldSteering);
  expect_the_checked_trajectory(ssttr, s, w, BackupManoeuvre::kStraighten);
}

/// turn90 in closed loop, commands guarded (valid one period and two sub-steps, as mcbf-controller sends
/// them); the controller answers until `silent_from` [s] and never again. The least signed distance of
/// either body's box to any obstacle, the least speed, and the final speed.
struct Silenced {
  double least_clearance = INFINITY, least_speed = INFINITY, final_speed = NAN;
};

Silenced silence_turn90(double silent_from, bool guarded) {
  const Scenario s = load_scenario(find_scenario("turn90"));
  Controller<Msttr> controller(s);
  const Msttr& model = controller.model();
  CommandGuard<Msttr> guard(model);
  Plant<Msttr> plant(model, controller.initial_state(), kSubstep);
  const std::vector<Obstacle> obstacles(s.obstacles);
  const ObstacleView view{obstacles.data(), static_cast<int>(obstacles.size())};
  Silenced out;
  Msttr::Input kept = Msttr::Input::Zero();
  const int per_period = static_cast<int>(kPeriodUs / kSubstepUs);
  const int n = static_cast<int>(std::lround((silent_from + 12.0) / kSubstep));
  for (int k = 0; k < n; ++k) {
    const int64_t utime = k * kSubstepUs;
    const double t = utime * 1e-6;
    if (k % per_period == 0 && t < silent_from - 1e-9) {
      const Command<Msttr>& c = controller.step(t, plant.state(), view);
      controller.plan();
      EXPECT_FALSE(is_fail_safe(c.status)) << "t = " << t;
      guard.receive(command<Msttr>(c.u_safe, utime + kPeriodUs + 2 * kSubstepUs, c.stop));
      kept = c.u_safe;
    }
    plant.apply(guarded ? guard.input(utime, plant.state()) : kept);
    plant.advance();
    const Msttr::State& x = plant.state();
    out.least_speed = std::min(out.least_speed, x[Msttr::kV]);
    for (const Body b : {Body::kTractor, Body::kTrailer})
      for (const Obstacle& o : obstacles)
        out.least_clearance = std::min(out.least_clearance, signed_distance(model.pose(x, b), model.footprint(b), o));
  }
  out.final_speed = plant.state()[Msttr::kV];
  return out;
}

TEST(CommandGuard, AControllerSilencedAnywhereInTurn90LeavesTheVehicleStoppedClear) {
  int contacts_without_guard = 0;
  for (double at = 1.0; at < 18.0; at += 1.3) {
    const Silenced g = silence_turn90(at, true);
    EXPECT_GT(g.least_clearance, 0.0) << "silenced at " << at << " s";
    EXPECT_GE(g.least_speed, -1e-9) << "silenced at " << at << " s";
    EXPECT_LT(std::abs(g.final_speed), 1e-9) << "silenced at " << at << " s: at rest";
    contacts_without_guard += silence_turn90(at, false).least_clearance <= 0.0;
  }
  // Measured: 10 of these 14 moments end in a contact when the last command is kept.
  EXPECT_GE(contacts_without_guard, 3) << "the last command kept must reach an obstacle";
}

}  // namespace
}  // namespace mcbf
