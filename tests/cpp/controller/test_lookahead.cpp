// The look-ahead off the control step (controller/lookahead.hpp, controller/latest_slot.hpp):
// - a LatestSlot hands over the latest value whole: taken in order, never torn, never an old one
//   after a new one, with a writer and a reader on two threads (also run under ThreadSanitizer);
// - the controller with plan() called after each step (detour.deferred, the default) finds and drives
//   the detours of cluttered, and is deterministic: the same states give the same commands;
// - plan() on a thread of its own, racing step() over a whole recorded run with resets in it: every
//   command finite and within the input bounds, detours adopted, nothing allocated by either thread.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/scenario/search.hpp"
#include "mcbf/sim/simulator.hpp"

namespace mcbf {
namespace {

struct Numbered {
  long seq = 0;
  std::array<long, 64> copies{};  // every entry = seq: a torn read shows a mix
};

TEST(LatestSlot, TakesOnlyWhatIsPublishedAndTheLatestWins) {
  LatestSlot<Numbered> slot;
  EXPECT_FALSE(slot.take());
  for (long v : {1L, 2L, 3L}) {
    slot.writing().seq = v;
    slot.publish();
  }
  ASSERT_TRUE(slot.take());
  EXPECT_EQ(slot.taken().seq, 3);
  EXPECT_FALSE(slot.take());  // nothing new
  EXPECT_EQ(slot.taken().seq, 3);
  slot.writing().seq = 4;  // written, not published
  EXPECT_FALSE(slot.take());
  slot.publish();
  ASSERT_TRUE(slot.take());
  EXPECT_EQ(slot.taken().seq, 4);
}

TEST(LatestSlot, AcrossTwoThreadsEveryValueIsWholeAndNoneIsOlderThanOneBefore) {
  LatestSlot<Numbered> slot;
  constexpr long kValues = 200000;
  std::atomic<bool> done{false};
  long torn = 0, backwards = 0, taken = 0, last = 0;
  std::thread reader([&] {
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);  // before the take: then it is the last
      if (!slot.take()) {
        if (finished) return;
        continue;
      }
      const Numbered& v = slot.taken();
      ++taken;
      for (long c : v.copies) torn += c != v.seq;
      backwards += v.seq <= last;
      last = v.seq;
    }
  });
  for (long v = 1; v <= kValues; ++v) {
    Numbered& w = slot.writing();
    w.seq = v;
    w.copies.fill(v);
    slot.publish();
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_GT(taken, 0);
  EXPECT_EQ(last, kValues) << "the last value published is the last one taken";
}

/// cluttered's closed loop (simulate(): plan() after every step), as recorded states and obstacles.
struct Recorded {
  Scenario scenario = load_scenario(find_scenario("cluttered"));
  SimulationLog log = simulate<Msttr, kObstacleCapacity>(scenario, scenario.safety.scheme);
  int steps() const { return static_cast<int>(log.control_t.size()); }
  Msttr::State state(int m) const { return log.measured_x.row(m).transpose(); }
  std::vector<Obstacle> obstacles(int m) const {
    std::vector<Obstacle> o(scenario.obstacles.begin(), scenario.obstacles.end());
    for (std::size_t j = 0; j < o.size(); ++j) {
      o[j].x = log.seen_obstacles(m, 3 * j);
      o[j].y = log.seen_obstacles(m, 3 * j + 1);
      o[j].radius = log.seen_obstacles(m, 3 * j + 2);
    }
    return o;
  }
};

const Recorded& recorded() {
  static const Recorded r;
  return r;
}

TEST(DeferredLookahead, IsTheDefaultAndTheRecordedRunDrivesDetours) {
  const Recorded& r = recorded();
  EXPECT_TRUE(r.scenario.detour.deferred);
  EXPECT_GT(r.log.on_detour.sum(), 0) << "cluttered's run drives a detour";
}

TEST(DeferredLookahead, PlanAfterEachStepIsDeterministicAndTheStepDoesNoLookaheadWork) {
  const Recorded& r = recorded();
  Controller<Msttr> a(r.scenario), b(r.scenario);
  int detour_steps = 0;
  for (int m = 0; m < r.steps(); ++m) {
    const std::vector<Obstacle> o = r.obstacles(m);
    const ObstacleView view{o.data(), static_cast<int>(o.size())};
    const Command<Msttr>& ca = a.step(r.log.control_t[m], r.state(m), view);
    const Command<Msttr>& cb = b.step(r.log.control_t[m], r.state(m), view);
    ASSERT_EQ(ca.u_safe, cb.u_safe) << "step " << m;
    ASSERT_EQ(ca.on_detour, cb.on_detour) << "step " << m;
    EXPECT_EQ(ca.lookahead_samples, 0) << "step " << m;
    detour_steps += ca.on_detour;
    EXPECT_EQ(a.plan(), b.plan()) << "step " << m;
  }
  EXPECT_GT(detour_steps, 0);
}

TEST(DeferredLookahead, OnAThreadOfItsOwnRacingTheStepAllIsSafeAndNothingAllocates) {
  const Recorded& r = recorded();
  Controller<Msttr> c(r.scenario);
  std::vector<std::vector<Obstacle>> obstacles;
  for (int m = 0; m < r.steps(); ++m) obstacles.push_back(r.obstacles(m));
  std::atomic<bool> done{false}, running{false};
  std::atomic<long> answers{0};
  std::thread planner([&] {
    running.store(true, std::memory_order_release);
    while (!done.load(std::memory_order_acquire))
      if (c.plan() > 0) answers.fetch_add(1, std::memory_order_relaxed);
  });
  // Counting from when the thread runs: its start-up is the runtime's (a sanitizer's allocates there).
  while (!running.load(std::memory_order_acquire)) std::this_thread::yield();
  test::AllocationCounter counter;
  int detour_steps = 0, bad = 0;
  const Msttr::Input u_max = c.model().input_max();
  for (int m = 0; m < r.steps(); ++m) {
    if (m == r.steps() / 3) c.reset();  // as the daemon does on a restarted stream, the planner busy
    const ObstacleView view{obstacles[m].data(), static_cast<int>(obstacles[m].size())};
    const Command<Msttr>& cmd = c.step(r.log.control_t[m], r.state(m), view);
    bad += !cmd.u_safe.allFinite() || (cmd.u_safe.cwiseAbs().array() > u_max.array() * (1 + 1e-9)).any();
    detour_steps += cmd.on_detour;
    std::this_thread::sleep_for(std::chrono::microseconds(100));  // a period's worth of room, scaled down
  }
  const std::size_t allocations = counter.count();
  done.store(true, std::memory_order_release);
  planner.join();
  EXPECT_EQ(bad, 0);
  EXPECT_GT(answers.load(), 10);
  EXPECT_GT(detour_steps, 0) << "the detours the planner thread found were driven";
  EXPECT_EQ(allocations, 0u) << "allocations by the step and the planner thread";
}

}  // namespace
}  // namespace mcbf
