// The deployed path of the daemon over real UDP multicast, inside a private network namespace this
// test makes for itself (unshare(CLONE_NEWNET), loopback up, 239.0.0.0/8 routed to it: no packet can
// leave the machine): after start-up, receiving a state, stepping the controller and publishing the
// command and diagnostics allocates nothing (counted with the test allocator, as the step's own test
// does), over the states of a whole closed-loop run of cluttered (detours, filter, MPC), with the
// look-ahead on the daemon's planner thread, whose allocations count as well. Skipped,
// with the reason, where a network namespace cannot be made (not root).
//
// Also the real-time options (mcbf/realtime.hpp): applied, they are what the kernel reports; a core
// or priority out of range is refused by its option name.

#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "mcbf/lcm/daemon.hpp"
#include "mcbf/realtime.hpp"
#include "mcbf/scenario/search.hpp"
#include "mcbf/sim/simulator.hpp"

namespace {

using namespace mcbf;
namespace io = mcbf::lcm_io;

constexpr const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

/// Moves this process into a network namespace of its own with multicast on loopback; the reason
/// when it cannot.
std::string private_network() {
  if (geteuid() != 0) return "needs root to make a network namespace";
  if (unshare(CLONE_NEWNET) != 0) return std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
  if (std::system("ip link set lo up && ip route add 239.0.0.0/8 dev lo") != 0) return "ip: cannot set up loopback";
  return "";
}

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Answers {
  int commands = 0;
  int64_t last_seq = -1;
  command_t msg{};
  void on_command(const lcm::ReceiveBuffer* b, const std::string&) {
    if (io::decode(b->data, static_cast<int>(b->data_size), msg)) {
      ++commands;
      last_seq = msg.state_seq;
    }
  }
};

TEST(DaemonOverUdp, ReceiveStepPublishAllocatesNothingAfterStartUp) {
  const std::string why = private_network();
  if (!why.empty()) GTEST_SKIP() << why;
  const Scenario scenario = load_scenario(find_scenario("cluttered"));
  const SimulationLog log = simulate<Msttr, kObstacleCapacity>(scenario, scenario.safety.scheme);
  const int M = static_cast<int>(log.control_t.size());
  const int per = (static_cast<int>(log.t.size()) - 1) / (M - 1);

  lcm::LCM daemon_side(kUrl), vehicle(kUrl);
  ASSERT_TRUE(daemon_side.good() && vehicle.good());
  DaemonOptions options;
  options.quiet = true;
  options.timeout = 5.0;
  options.planner_thread = true;  // as deployed: the look-ahead on its own thread, counted too
  ControllerDaemon<Msttr> daemon(daemon_side, scenario, scenario.safety.scheme, options, monotonic_s,
                                 [] { return int64_t{0}; });
  Answers answers;
  vehicle.subscribe(io::kCommandChannel, &Answers::on_command, &answers);

  // Start-up: the first states (first message on each channel, the messages' buffers grown to size).
  constexpr int kStartUp = 5;
  std::vector<Obstacle> discs(log.num_obstacles);
  state_t state{};
  obstacles_t obstacles{};
  std::vector<uint8_t> buffer(1 << 16);
  std::size_t allocations = 0;
  int counted = 0;
  for (int m = 0; m < M; ++m) {
    const int k = std::min(m * per, static_cast<int>(log.t.size()) - 1);
    const int64_t utime = static_cast<int64_t>(std::llround(log.control_t[m] * 1e6)) + 1;
    for (int j = 0; j < log.num_obstacles; ++j) {
      discs[j] = scenario.obstacles[j];
      discs[j].x = log.obstacles(k, 3 * j);
      discs[j].y = log.obstacles(k, 3 * j + 1);
      discs[j].radius = log.obstacles(k, 3 * j + 2);
    }
    io::write_obstacles(utime, discs.data(), log.num_obstacles, obstacles);
    io::write_state<Msttr>(utime, m + 1, log.x.row(k).transpose(), state);
    int n = obstacles.getEncodedSize();
    obstacles.encode(buffer.data(), 0, n);
    vehicle.publish(io::kObstaclesChannel, buffer.data(), n);
    n = state.getEncodedSize();
    state.encode(buffer.data(), 0, n);
    vehicle.publish(io::kStateChannel, buffer.data(), n);

    const int before = daemon.counters().states;
    {
      test::AllocationCounter counter;
      for (int tries = 0; tries < 10 && daemon.counters().states == before; ++tries) daemon.spin_once(1.0);
      if (m >= kStartUp) {
        allocations += counter.count();
        ++counted;
      }
    }
    ASSERT_EQ(daemon.counters().states, before + 1) << "state " << m + 1 << " was not answered";
    for (int tries = 0; tries < 10 && answers.last_seq != m + 1; ++tries) vehicle.handleTimeout(1000);
    ASSERT_EQ(answers.last_seq, m + 1);
  }
  EXPECT_GT(counted, 300);
  EXPECT_EQ(allocations, 0u) << "over " << counted << " states received, stepped and answered (the planner "
                             << "thread's look-ahead included: " << daemon.plans() << " answers did work)";
  EXPECT_TRUE(daemon.planner_threaded());
  EXPECT_GT(daemon.plans(), 10);
  EXPECT_EQ(daemon.counters().rejected, 0);
}

TEST(Realtime, AppliedOptionsAreWhatTheKernelReports) {
  RealtimeOptions o;
  o.cpu = 0;
  const RealtimeOutcome r = apply_realtime(o);
  ASSERT_TRUE(r.ok) << r.error;
  cpu_set_t set;
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(CPU_COUNT(&set), 1);
  EXPECT_TRUE(CPU_ISSET(0, &set));
  EXPECT_NE(describe_realtime(o).find("cpu 0"), std::string::npos) << describe_realtime(o);
  if (geteuid() != 0) GTEST_SKIP() << "SCHED_FIFO and mlockall need root";
  o.fifo_priority = 10;
  o.lock_memory = true;
  o.prefault_heap_bytes = 1 << 20;
  const RealtimeOutcome fifo = apply_realtime(o);
  ASSERT_TRUE(fifo.ok) << fifo.error;
  EXPECT_EQ(sched_getscheduler(0), SCHED_FIFO);
  EXPECT_NE(describe_realtime(o).find("SCHED_FIFO 10"), std::string::npos) << describe_realtime(o);
  sched_param p{};
  sched_setscheduler(0, SCHED_OTHER, &p);  // back to the ordinary scheduler for the rest of the process
  munlockall();
}

TEST(Realtime, OutOfRangeValuesAreRefusedByName) {
  RealtimeOptions o;
  o.cpu = 4096;
  RealtimeOutcome r = apply_realtime(o);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error.rfind("--cpu = 4096", 0), 0u) << r.error;
  o.cpu = -1;
  o.fifo_priority = 200;
  r = apply_realtime(o);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error.rfind("--rt-priority = 200: expected 1..99", 0), 0u) << r.error;
}

}  // namespace
