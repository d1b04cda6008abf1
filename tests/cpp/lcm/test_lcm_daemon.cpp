// The controller daemon in-process over memq://, with a fake clock: answers equal a Controller stepped
// directly with the same inputs; the watchdog's fail-safe commands start within the timeout and repeat
// at the control period; malformed and NaN messages are rejected and counted while the daemon keeps
// answering; a restarted state stream resets the controller (its answer equals a fresh controller's);
// a resent state gets the same command without a second step; stale obstacles give the fail-safe;
// shapes on their own channel join the discs (each channel replacing its own list), are refused by
// name when malformed, and go stale as the discs do.

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "mcbf/lcm/daemon.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/scenario/search.hpp"

namespace {

using namespace mcbf;
namespace io = mcbf::lcm_io;

std::string scenario_path() { return find_scenario("turn90"); }

struct Received {
  std::vector<command_t> commands;
  std::vector<diagnostics_t> diagnostics;
  void on_command(const lcm::ReceiveBuffer* b, const std::string&) {
    command_t m;
    ASSERT_TRUE(io::decode(b->data, static_cast<int>(b->data_size), m));
    commands.push_back(m);
  }
  void on_diag(const lcm::ReceiveBuffer* b, const std::string&) {
    diagnostics_t m;
    ASSERT_TRUE(io::decode(b->data, static_cast<int>(b->data_size), m));
    diagnostics.push_back(m);
  }
};

class DaemonTest : public ::testing::Test {
 protected:
  DaemonTest() : lcm_("memq://"), scenario_(load_scenario(scenario_path())) {
    lcm_.subscribe(io::kCommandChannel, &Received::on_command, &rx_);
    lcm_.subscribe(io::kDiagnosticsChannel, &Received::on_diag, &rx_);
  }

  void make(DaemonOptions o = {}) {
    o.quiet = true;
    daemon_ = std::make_unique<ControllerDaemon<Msttr>>(
        lcm_, scenario_, scenario_.safety.scheme, o, [this] { return now_; }, [this] { return wall_; });
  }

  /// Delivers every queued message (memq: each publish is one handle()).
  void pump() {
    for (int i = 0; i < 100; ++i) {
      if (lcm_.handleTimeout(0) <= 0) break;
    }
    daemon_->check_watchdog();
    for (int i = 0; i < 100; ++i) {
      if (lcm_.handleTimeout(0) <= 0) break;
    }
  }

  void send_obstacles(int64_t utime, const std::vector<Obstacle>& obs) {
    obstacles_t m;
    io::write_obstacles(utime, obs.data(), static_cast<int>(obs.size()), m);
    lcm_.publish(io::kObstaclesChannel, &m);
  }
  void send_shapes(int64_t utime, const std::vector<Obstacle>& obs) {
    obstacle_shapes_t m;
    io::write_obstacle_shapes(utime, obs.data(), static_cast<int>(obs.size()), m);
    lcm_.publish(io::kObstacleShapesChannel, &m);
  }
  void send_state(int64_t utime, int64_t seq, const Msttr::State& x) {
    state_t m;
    io::write_state<Msttr>(utime, seq, x, m);
    lcm_.publish(io::kStateChannel, &m);
  }

  Msttr::State x0() const {
    Controller<Msttr> c(scenario_);
    return initial_state(scenario_, c.model(), c.reference());
  }

  lcm::LCM lcm_;
  Scenario scenario_;
  Received rx_;
  double now_ = 1000.0;
  int64_t wall_ = 1;
  std::unique_ptr<ControllerDaemon<Msttr>> daemon_;
};

TEST_F(DaemonTest, AnswersEachStateLikeTheControllerItself) {
  make();
  Controller<Msttr> reference(scenario_);  // the same controller, stepped directly
  const Msttr::State x = x0();
  const double period = reference.period();
  for (int k = 0; k < 5; ++k) {
    const int64_t utime = 5'000'000 + std::llround(k * period * 1e6);  // t0 = the first state's utime
    Msttr::State xk = x;
    xk[Msttr::kX1] += 0.8 * k;
    send_obstacles(utime, scenario_.obstacles);
    send_state(utime, k, xk);
    now_ += period;
    pump();
    ASSERT_EQ(rx_.commands.size(), static_cast<std::size_t>(k + 1));
    const command_t& c = rx_.commands.back();
    EXPECT_EQ(c.state_seq, k);
    EXPECT_EQ(c.state_utime, utime);
    const double t = static_cast<double>(utime - 5'000'000) / 1e6;  // the daemon's documented time base
    const Command<Msttr>& want =
        reference.step(t, xk, ObstacleView{scenario_.obstacles.data(), static_cast<int>(scenario_.obstacles.size())});
    EXPECT_EQ(c.status, static_cast<int>(want.status));
    for (int i = 0; i < Msttr::kNu; ++i) {
      EXPECT_DOUBLE_EQ(c.u_safe[i], want.u_safe[i]) << "input " << i << " step " << k;
      EXPECT_DOUBLE_EQ(c.u_nom[i], want.u_nom[i]);
    }
    const diagnostics_t& d = rx_.diagnostics.back();
    EXPECT_EQ(d.state_seq, k);
    EXPECT_EQ(d.num_barriers, reference.filter_result().num_barriers);
    EXPECT_GT(d.num_barriers, 0);
    for (int i = 0; i < d.num_barriers; ++i) {
      EXPECT_DOUBLE_EQ(d.barrier_values[i], reference.filter_result().barriers[i].h);
      EXPECT_EQ(d.barrier_names[i], reference.filter().barrier_name(reference.filter_result().barriers[i].id));
    }
    EXPECT_EQ(d.scenario, "turn90");
    EXPECT_EQ(d.num_obstacles, static_cast<int>(scenario_.obstacles.size()));
  }
  EXPECT_EQ(daemon_->counters().states, 5);
  EXPECT_EQ(daemon_->counters().fail_safe_commands, 0);
}

TEST_F(DaemonTest, WatchdogSendsFailSafeWithinTheTimeoutAtThePeriodThenResumes) {
  DaemonOptions o;
  o.timeout = 0.5;
  make(o);
  const double period = daemon_->controller().period();
  send_obstacles(0, scenario_.obstacles);
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  // Silence: nothing up to the timeout, then fail-safe commands every period.
  const double start = now_;
  std::vector<double> fail_safe_times;
  for (int i = 1; i <= 200; ++i) {
    now_ = start + i * 0.01;
    pump();
    while (rx_.commands.size() > 1 + fail_safe_times.size()) fail_safe_times.push_back(now_ - start);
  }
  ASSERT_GE(fail_safe_times.size(), 5u);
  EXPECT_GT(fail_safe_times.front(), o.timeout);
  EXPECT_LE(fail_safe_times.front(), o.timeout + 0.0101);  // at the first check after the timeout
  for (std::size_t i = 1; i < fail_safe_times.size(); ++i)
    EXPECT_NEAR(fail_safe_times[i] - fail_safe_times[i - 1], period, 0.0101);
  for (std::size_t i = 1; i < rx_.commands.size(); ++i) {
    EXPECT_EQ(rx_.commands[i].state_seq, -1);
    EXPECT_EQ(rx_.commands[i].status, static_cast<int>(ControllerStatus::kStaleState));
    EXPECT_EQ(rx_.commands[i].status_text, "stale_state");
    EXPECT_EQ(rx_.diagnostics[i].num_barriers, 0);
  }
  // The fail-safe brakes: jerk towards a = -a_max at v = 4 m/s, steering held.
  const command_t& f = rx_.commands.back();
  EXPECT_LT(f.u_safe[Msttr::kJerk], 0.0);
  EXPECT_EQ(f.u_safe[Msttr::kOmega1], 0.0);
  EXPECT_EQ(f.u_safe[Msttr::kOmega2], 0.0);
  EXPECT_TRUE(daemon_->watchdog().stale());

  // State returns: normal control, the controller reset (its answer equals a fresh controller's).
  const std::size_t before = rx_.commands.size();
  send_obstacles(2'000'000, scenario_.obstacles);
  send_state(2'000'000, 1, x0());
  now_ += 0.001;
  pump();
  ASSERT_EQ(rx_.commands.size(), before + 1);
  EXPECT_EQ(rx_.commands.back().state_seq, 1);
  EXPECT_NE(rx_.commands.back().status, static_cast<int>(ControllerStatus::kStaleState));
  EXPECT_EQ(daemon_->counters().resumes, 1);
  Controller<Msttr> fresh(scenario_);
  const Command<Msttr>& want =
      fresh.step(2.0, x0(), ObstacleView{scenario_.obstacles.data(), static_cast<int>(scenario_.obstacles.size())});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands.back().u_safe[i], want.u_safe[i]);
  EXPECT_FALSE(daemon_->watchdog().stale());
}

TEST_F(DaemonTest, WaitingBeforeTheFirstStateThenStaleOnceAStreamStops) {
  make();
  now_ += 0.51;
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  // Before any state: the fail-safe command, but status waiting (no alarm), and no set-point to
  // integrate from for the MSTTR.
  EXPECT_EQ(rx_.commands[0].status, static_cast<int>(ControllerStatus::kWaiting));
  EXPECT_EQ(rx_.commands[0].status_text, "waiting");
  EXPECT_EQ(rx_.commands[0].setpoint_valid, 0);
  EXPECT_EQ(rx_.diagnostics[0].fail_safe_commands, 0);  // waiting is no alarm: not counted as one
  EXPECT_EQ(daemon_->counters().waiting_commands, 1);
  // The first state is answered normally (not counted as a resumed stream) ...
  send_obstacles(600'000, scenario_.obstacles);
  send_state(600'000, 0, x0());
  now_ += 0.001;
  pump();
  EXPECT_EQ(rx_.commands.back().state_seq, 0);
  EXPECT_EQ(rx_.commands.back().setpoint_valid, 1);
  EXPECT_EQ(rx_.commands.back().period_s, daemon_->controller().period());
  EXPECT_EQ(daemon_->counters().resumes, 0);
  // ... and once it stops, the watchdog says stale_state.
  now_ += 0.6;
  pump();
  EXPECT_EQ(rx_.commands.back().state_seq, -1);
  EXPECT_EQ(rx_.commands.back().status, static_cast<int>(ControllerStatus::kStaleState));
  EXPECT_EQ(daemon_->counters().fail_safe_commands, 1);
  EXPECT_EQ(rx_.diagnostics.back().fail_safe_commands, 1);
}

TEST_F(DaemonTest, MalformedMessagesAreCountedAndTheDaemonKeepsAnswering) {
  make();
  const uint8_t garbage[7] = {1, 2, 3, 4, 5, 6, 7};
  lcm_.publish(io::kStateChannel, garbage, sizeof garbage);
  lcm_.publish(io::kObstaclesChannel, garbage, sizeof garbage);
  command_t wrong_type;  // a valid message of another type on the state channel
  wrong_type.nu = 0;
  lcm_.publish(io::kStateChannel, &wrong_type);
  state_t ssttr_state;
  io::write_state<Ssttr>(0, 0, Ssttr::State::Zero(), ssttr_state);
  lcm_.publish(io::kStateChannel, &ssttr_state);
  Msttr::State nan_state = x0();
  nan_state[Msttr::kV] = std::numeric_limits<double>::quiet_NaN();
  send_state(0, 0, nan_state);
  pump();
  EXPECT_TRUE(rx_.commands.empty());
  EXPECT_EQ(daemon_->counters().rejected, 5);
  EXPECT_EQ(daemon_->counters().rejected_by_reason[static_cast<int>(io::Rejection::kDecode)], 3);
  EXPECT_EQ(daemon_->counters().rejected_by_reason[static_cast<int>(io::Rejection::kModel)], 1);
  EXPECT_EQ(daemon_->counters().rejected_by_reason[static_cast<int>(io::Rejection::kNonFinite)], 1);

  send_obstacles(0, scenario_.obstacles);
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  EXPECT_EQ(rx_.commands[0].state_seq, 0);
  EXPECT_EQ(rx_.diagnostics[0].rejected_messages, 5);
  // The field, the value and what was expected, not just the reason code.
  EXPECT_EQ(rx_.diagnostics[0].last_rejection, "state: non_finite: x[2] (v) = nan: expected a finite number");
}

TEST_F(DaemonTest, ObstaclesWithNanAreRejectedAndThePreviousOnesKept) {
  make();
  send_obstacles(0, scenario_.obstacles);
  std::vector<Obstacle> bad = scenario_.obstacles;
  bad[0].x = std::numeric_limits<double>::quiet_NaN();
  send_obstacles(0, bad);
  std::vector<Obstacle> negative = scenario_.obstacles;
  negative[1].radius = -1.0;
  send_obstacles(0, negative);
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  EXPECT_EQ(daemon_->counters().rejected, 2);
  EXPECT_EQ(rx_.diagnostics[0].last_rejection, "obstacles: radius_not_positive: radius[1] = -1: expected > 0");
  EXPECT_EQ(rx_.diagnostics[0].num_obstacles, static_cast<int>(scenario_.obstacles.size()));
  Controller<Msttr> direct(scenario_);
  const Command<Msttr>& want =
      direct.step(0.0, x0(), ObstacleView{scenario_.obstacles.data(), static_cast<int>(scenario_.obstacles.size())});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands[0].u_safe[i], want.u_safe[i]);
}

TEST_F(DaemonTest, RestartedStateStreamResetsTheController) {
  make();
  const double period = daemon_->controller().period();
  Msttr::State x = x0();
  for (int k = 0; k < 4; ++k) {
    send_obstacles(std::llround(k * period * 1e6), scenario_.obstacles);
    send_state(std::llround(k * period * 1e6), k, x);
    now_ += period;
    pump();
  }
  ASSERT_EQ(rx_.commands.size(), 4u);
  // The plant restarts: seq and utime from 0 again.
  send_obstacles(0, scenario_.obstacles);
  send_state(0, 0, x);
  now_ += period;
  pump();
  ASSERT_EQ(rx_.commands.size(), 5u);
  EXPECT_EQ(daemon_->counters().restarts, 1);
  EXPECT_EQ(rx_.commands.back().state_seq, 0);
  EXPECT_EQ(rx_.commands.back().status, rx_.commands.front().status);
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands.back().u_safe[i], rx_.commands.front().u_safe[i]);
}

TEST_F(DaemonTest, ResentStateGetsTheSameCommandWithoutASecondStep) {
  make();
  send_obstacles(0, scenario_.obstacles);
  send_state(0, 0, x0());
  pump();
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 2u);
  EXPECT_EQ(daemon_->counters().states, 1);
  EXPECT_EQ(daemon_->counters().duplicates, 1);
  EXPECT_EQ(rx_.commands[0].u_safe, rx_.commands[1].u_safe);
  EXPECT_EQ(rx_.commands[0].utime, rx_.commands[1].utime);
}

TEST_F(DaemonTest, StaleOrMissingObstaclesGiveTheFailSafeAnsweringTheState) {
  DaemonOptions o;
  o.obstacle_timeout = 1.0;
  make(o);
  send_state(0, 0, x0());  // no obstacles message yet
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  EXPECT_EQ(rx_.commands[0].state_seq, 0);
  EXPECT_EQ(rx_.commands[0].status, static_cast<int>(ControllerStatus::kStaleState));
  send_obstacles(0, scenario_.obstacles);
  send_state(200'000, 1, x0());  // 0.2 s old: fine
  pump();
  EXPECT_NE(rx_.commands.back().status, static_cast<int>(ControllerStatus::kStaleState));
  send_state(1'200'000, 2, x0());  // 1.2 s old
  pump();
  EXPECT_EQ(rx_.commands.back().state_seq, 2);
  EXPECT_EQ(rx_.commands.back().status, static_cast<int>(ControllerStatus::kStaleState));
  EXPECT_EQ(daemon_->counters().stale_obstacle_commands, 2);
}

TEST_F(DaemonTest, MovingObstaclesAreAdvancedToTheStateTime) {
  make();
  std::vector<Obstacle> moving = scenario_.obstacles;
  moving[0].vx = 1.0;
  moving[0].vy = -0.5;
  send_obstacles(0, moving);
  send_state(300'000, 0, x0());  // 0.3 s later
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  std::vector<Obstacle> at_state = moving;
  for (Obstacle& ob : at_state) ob = ob.advanced(0.3);
  Controller<Msttr> direct(scenario_);
  const Command<Msttr>& want = direct.step(0.0, x0(), ObstacleView{at_state.data(), static_cast<int>(at_state.size())});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands[0].u_safe[i], want.u_safe[i]);
  EXPECT_NEAR(rx_.diagnostics[0].obstacle_age_s, 0.3, 1e-12);
}

namespace shapes {

/// A box on the approach straight just ahead of the vehicle and a wall along its right.
std::vector<Obstacle> box_and_wall() {
  return {Obstacle::box(6.5, 1.2, 0.3, 2.0, 1.6), Obstacle::segment(0.0, -3.0, 25.0, -3.0, 0.2)};
}

std::vector<Obstacle> concat(std::vector<Obstacle> a, const std::vector<Obstacle>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace shapes

TEST_F(DaemonTest, ShapesAreSteppedLikeTheControllerItselfAfterTheDiscs) {
  make();
  const std::vector<Obstacle> seen = shapes::box_and_wall();
  send_obstacles(0, scenario_.obstacles);
  send_shapes(0, seen);
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  const std::vector<Obstacle> all = shapes::concat(scenario_.obstacles, seen);
  Controller<Msttr> direct(scenario_);
  const Command<Msttr>& want = direct.step(0.0, x0(), ObstacleView{all.data(), static_cast<int>(all.size())});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands[0].u_safe[i], want.u_safe[i]) << i;
  EXPECT_EQ(rx_.diagnostics[0].num_obstacles, static_cast<int>(all.size()));
  ASSERT_EQ(rx_.diagnostics[0].num_barriers, direct.filter_result().num_barriers);
  for (int i = 0; i < rx_.diagnostics[0].num_barriers; ++i) {  // obstacle indices: the discs', then the shapes'
    EXPECT_EQ(rx_.diagnostics[0].barrier_names[i], direct.filter().barrier_name(direct.filter_result().barriers[i].id));
    EXPECT_DOUBLE_EQ(rx_.diagnostics[0].barrier_values[i], direct.filter_result().barriers[i].h) << i;
  }
  // The shapes mattered: the discs alone give another command.
  Controller<Msttr> discs_only(scenario_);
  const Command<Msttr>& without = discs_only.step(
      0.0, x0(), ObstacleView{scenario_.obstacles.data(), static_cast<int>(scenario_.obstacles.size())});
  EXPECT_NE(rx_.commands[0].u_safe, std::vector<double>(without.u_safe.data(), without.u_safe.data() + Msttr::kNu));
  EXPECT_GT(rx_.diagnostics[0].num_barriers, discs_only.filter_result().num_barriers);
}

TEST_F(DaemonTest, EachChannelReplacesOnlyItsOwnList) {
  make();
  const std::vector<Obstacle> seen = shapes::box_and_wall();
  send_shapes(0, seen);  // shapes only: no discs message is needed
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  EXPECT_NE(rx_.commands[0].status, static_cast<int>(ControllerStatus::kStaleState));
  EXPECT_EQ(rx_.diagnostics[0].num_obstacles, 2);
  Controller<Msttr> direct(scenario_);
  const Command<Msttr>& want0 = direct.step(0.0, x0(), ObstacleView{seen.data(), 2});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands[0].u_safe[i], want0.u_safe[i]);

  // Discs arrive; then a shapes message with the wall only replaces the box and the wall, not the discs.
  send_obstacles(200'000, scenario_.obstacles);
  send_shapes(200'000, {seen[1]});
  send_state(200'000, 1, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 2u);
  const std::vector<Obstacle> all = shapes::concat(scenario_.obstacles, {seen[1]});
  EXPECT_EQ(rx_.diagnostics[1].num_obstacles, static_cast<int>(all.size()));
  const Command<Msttr>& want1 = direct.step(0.2, x0(), ObstacleView{all.data(), static_cast<int>(all.size())});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands[1].u_safe[i], want1.u_safe[i]);
}

TEST_F(DaemonTest, MalformedShapesAreRefusedByNameAndThePreviousOnesKept) {
  make();
  const std::vector<Obstacle> seen = shapes::box_and_wall();
  send_shapes(0, seen);
  obstacle_shapes_t bad;
  io::write_obstacle_shapes(0, seen.data(), 2, bad);
  bad.vertex_x[0] = 0.0;
  bad.vertex_y[0] = 0.0;  // the box's first corner at its centre: not convex there
  lcm_.publish(io::kObstacleShapesChannel, &bad);
  const uint8_t garbage[5] = {9, 9, 9, 9, 9};
  lcm_.publish(io::kObstacleShapesChannel, garbage, sizeof garbage);
  io::write_obstacle_shapes(0, seen.data(), 2, bad);
  bad.kind[1] = static_cast<int8_t>(ShapeKind::kBox);  // a box of 2 vertices
  lcm_.publish(io::kObstacleShapesChannel, &bad);
  io::write_obstacle_shapes(0, seen.data(), 2, bad);
  std::swap(bad.vertex_x[1], bad.vertex_x[3]);  // the box clockwise
  std::swap(bad.vertex_y[1], bad.vertex_y[3]);
  lcm_.publish(io::kObstacleShapesChannel, &bad);
  send_state(0, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  const DaemonCounters& c = daemon_->counters();
  EXPECT_EQ(c.rejected, 4);
  EXPECT_EQ(c.rejected_by_reason[static_cast<int>(io::Rejection::kShape)], 2);
  EXPECT_EQ(c.rejected_by_reason[static_cast<int>(io::Rejection::kVertices)], 1);
  EXPECT_EQ(c.rejected_by_reason[static_cast<int>(io::Rejection::kDecode)], 1);
  EXPECT_EQ(rx_.diagnostics[0].rejected_messages, 4);
  EXPECT_EQ(rx_.diagnostics[0].last_rejection,
            "obstacle_shapes: invalid_shape: obstacles[0].vertices[1]: the core is not convex and counter-clockwise "
            "there");
  EXPECT_EQ(rx_.diagnostics[0].num_obstacles, 2);  // the good message's
  Controller<Msttr> direct(scenario_);
  const Command<Msttr>& want = direct.step(0.0, x0(), ObstacleView{seen.data(), 2});
  for (int i = 0; i < Msttr::kNu; ++i) EXPECT_DOUBLE_EQ(rx_.commands[0].u_safe[i], want.u_safe[i]);
}

TEST_F(DaemonTest, AStaleChannelGivesTheFailSafeWhateverTheOther) {
  DaemonOptions o;
  o.obstacle_timeout = 1.0;
  make(o);
  send_shapes(0, shapes::box_and_wall());
  send_state(200'000, 0, x0());
  pump();
  ASSERT_EQ(rx_.commands.size(), 1u);
  EXPECT_NE(rx_.commands[0].status, static_cast<int>(ControllerStatus::kStaleState));
  send_obstacles(300'000, scenario_.obstacles);  // discs once, then only shapes
  send_shapes(1'000'000, shapes::box_and_wall());
  send_state(1'200'000, 1, x0());  // the shapes 0.2 s old, the discs 0.9 s
  pump();
  EXPECT_NE(rx_.commands.back().status, static_cast<int>(ControllerStatus::kStaleState));
  EXPECT_NEAR(rx_.diagnostics.back().obstacle_age_s, 0.9, 1e-12);
  send_shapes(1'400'000, shapes::box_and_wall());
  send_state(1'500'000, 2, x0());  // the discs 1.2 s old
  pump();
  EXPECT_EQ(rx_.commands.back().state_seq, 2);
  EXPECT_EQ(rx_.commands.back().status, static_cast<int>(ControllerStatus::kStaleState));
  EXPECT_EQ(daemon_->counters().stale_obstacle_commands, 1);
}

}  // namespace
