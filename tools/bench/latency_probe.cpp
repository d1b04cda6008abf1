// mcbf-latency-probe: how long a deployed mcbf-controller takes to answer, seen from the vehicle's
// side of LCM. The probe plays the vehicle interface: it publishes the obstacles and a state, and
// timestamps (steady clock, in this process) the command whose state_seq echoes it; then it waits
// for the next tick of its own period (absolute clock_nanosleep, so no drift and no queueing) and
// does it again. The states and obstacles are those of the scenario's in-process closed-loop run
// (mcbf::simulate), replayed in order with utime advancing by the control period, so the daemon
// runs its real work: MPC, filter, detour checks, as on the road.
//
//   mcbf-latency-probe --scenario NAME [--lcm-url URL] [--samples 10000] [--interval-us 5000]
//                      [--warmup 200] [--answer-timeout-ms 100] [--cpu N] [--rt-priority P]
//                      [--lock-memory] [--json FILE]
//
// Prints (or writes) one JSON document: the latency percentiles [µs] over the samples after the
// warm-up, the daemon's own step time from its diagnostics (so the transport's share is the
// difference), the lost answers, and the probe's own scheduling. The probe takes the same real-time
// options as the daemon (mcbf/realtime.hpp). Run it inside a private network namespace, as
// `mcbf bench` does: UDP multicast then never leaves the machine.
#include <lcm/lcm-cpp.hpp>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mcbf/lcm/wire.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/realtime.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/scenario/search.hpp"
#include "mcbf/sim/simulator.hpp"
#include "percentiles.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string scenario, url, json;
  long samples = 10000, warmup = 200;
  long interval_us = 5000;
  int answer_timeout_ms = 100;
  mcbf::RealtimeOptions realtime;
};

const char* const kUsage =
    "usage: mcbf-latency-probe --scenario NAME|PATH [--lcm-url URL] [--samples N] [--interval-us US]\n"
    "                          [--warmup N] [--answer-timeout-ms MS] [--cpu N] [--rt-priority P]\n"
    "                          [--lock-memory] [--json FILE]\n";

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "mcbf-latency-probe: %s\n%s", what.c_str(), kUsage);
  std::exit(2);
}

long integer(const char* name, const char* v, long lo) {
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (end == v || *end != '\0' || x < lo)
    usage_error(std::string(name) + " = '" + v + "': expected an integer >= " + std::to_string(lo));
  return x;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      std::exit(0);
    }
    if (a == "--lock-memory") {
      o.realtime.lock_memory = true;
      continue;
    }
    if (i + 1 >= argc) usage_error(a + ": " + (a.rfind("--", 0) == 0 ? "missing value" : "unknown argument"));
    const char* v = argv[++i];
    if (a == "--scenario") o.scenario = v;
    else if (a == "--lcm-url") o.url = v;
    else if (a == "--json") o.json = v;
    else if (a == "--samples") o.samples = integer("--samples", v, 1);
    else if (a == "--warmup") o.warmup = integer("--warmup", v, 0);
    else if (a == "--interval-us") o.interval_us = integer("--interval-us", v, 1);
    else if (a == "--answer-timeout-ms") o.answer_timeout_ms = static_cast<int>(integer("--answer-timeout-ms", v, 1));
    else if (a == "--cpu") o.realtime.cpu = static_cast<int>(integer("--cpu", v, 0));
    else if (a == "--rt-priority") o.realtime.fifo_priority = static_cast<int>(integer("--rt-priority", v, 1));
    else usage_error(a + ": unknown option");
  }
  if (o.scenario.empty()) usage_error("--scenario is required");
  return o;
}

using mcbf::bench::json;
using mcbf::bench::percentiles;

/// The answer being waited for, filled by the command handler.
struct Inbox {
  int64_t waiting_for = -1;
  bool answered = false;
  Clock::time_point at{};
  double step_us = NAN;  // the daemon's step time of that answer (diagnostics)
  mcbf::command_t command{};
  mcbf::diagnostics_t diagnostics{};

  void on_command(const lcm::ReceiveBuffer* rb, const std::string&) {
    const auto now = Clock::now();
    if (!mcbf::lcm_io::decode(rb->data, static_cast<int>(rb->data_size), command)) return;
    if (command.state_seq == waiting_for && !answered) {
      answered = true;
      at = now;
    }
  }
  void on_diagnostics(const lcm::ReceiveBuffer* rb, const std::string&) {
    if (!mcbf::lcm_io::decode(rb->data, static_cast<int>(rb->data_size), diagnostics)) return;
    if (diagnostics.state_seq == waiting_for) step_us = diagnostics.step_time_us;
  }
};

template <class Model>
int probe(const Options& o, const mcbf::Scenario& scenario) {
  // The states and obstacles of every control step of the scenario's own closed-loop run.
  const mcbf::SimulationLog log = mcbf::simulate<Model, mcbf::kObstacleCapacity>(scenario, scenario.safety.scheme);
  const int M = static_cast<int>(log.control_t.size());
  const int K = static_cast<int>(log.t.size());
  if (M < 2) {
    std::fprintf(stderr, "mcbf-latency-probe: %s: the run has fewer than two control steps\n", scenario.name.c_str());
    return 2;
  }
  const int per = (K - 1) / (M - 1);
  const double period = log.control_t[1] - log.control_t[0];
  std::vector<mcbf::state_t> states(M);
  std::vector<mcbf::obstacles_t> obstacles(M);
  std::vector<mcbf::Obstacle> discs(log.num_obstacles);

  lcm::LCM lcm(o.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mcbf-latency-probe: cannot open LCM (%s)\n", o.url.empty() ? "default URL" : o.url.c_str());
    return 1;
  }
  Inbox inbox;
  lcm.subscribe(mcbf::lcm_io::kCommandChannel, &Inbox::on_command, &inbox);
  lcm.subscribe(mcbf::lcm_io::kDiagnosticsChannel, &Inbox::on_diagnostics, &inbox);
  std::vector<uint8_t> buffer(1 << 16);
  auto send = [&](const char* channel, const auto& msg) {
    const int n = msg.getEncodedSize();
    msg.encode(buffer.data(), 0, n);
    lcm.publish(channel, buffer.data(), static_cast<unsigned int>(n));
  };
  const mcbf::RealtimeOutcome rt = mcbf::apply_realtime(o.realtime);
  if (!rt.ok) {
    std::fprintf(stderr, "mcbf-latency-probe: %s\n", rt.error.c_str());
    return 3;
  }

  // The controller must be listening before the first state counts: wait for its watchdog's voice.
  inbox.waiting_for = -1;
  const auto heard_by = Clock::now() + std::chrono::seconds(10);
  while (!inbox.answered && Clock::now() < heard_by) lcm.handleTimeout(50);
  if (!inbox.answered) {
    std::fprintf(stderr, "mcbf-latency-probe: no command heard on %s within 10 s: is mcbf-controller running?\n",
                 mcbf::lcm_io::kCommandChannel);
    return 1;
  }

  std::vector<double> latency, step;
  latency.reserve(o.samples);
  step.reserve(o.samples);
  long lost = 0;
  timespec tick{};
  clock_gettime(CLOCK_MONOTONIC, &tick);
  const int64_t period_us = static_cast<int64_t>(std::llround(period * 1e6));
  for (long i = 0; i < o.warmup + o.samples; ++i) {
    const int m = static_cast<int>(i % M);
    const int k = std::min(m * per, K - 1);
    const int64_t utime = (i + 1) * period_us;  // simulated time: the daemon steps as on the road
    typename Model::State x = log.x.row(k).transpose();
    for (int j = 0; j < log.num_obstacles; ++j) {
      discs[j] = scenario.obstacles[j];
      discs[j].x = log.obstacles(k, 3 * j);
      discs[j].y = log.obstacles(k, 3 * j + 1);
      discs[j].radius = log.obstacles(k, 3 * j + 2);
    }
    mcbf::lcm_io::write_obstacles(utime, discs.data(), log.num_obstacles, obstacles[m]);
    mcbf::lcm_io::write_state<Model>(utime, i + 1, x, states[m]);
    send(mcbf::lcm_io::kObstaclesChannel, obstacles[m]);
    inbox.waiting_for = i + 1;
    inbox.answered = false;
    inbox.step_us = NAN;
    const auto sent = Clock::now();
    send(mcbf::lcm_io::kStateChannel, states[m]);
    const auto give_up = sent + std::chrono::milliseconds(o.answer_timeout_ms);
    while (!inbox.answered && Clock::now() < give_up) {
      const int left =
          static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(give_up - Clock::now()).count());
      lcm.handleTimeout(std::max(1, left));
    }
    // The diagnostics follow the command (outside the timed interval): wait a little for them.
    const auto diagnostics_by = Clock::now() + std::chrono::milliseconds(5);
    while (inbox.answered && std::isnan(inbox.step_us) && Clock::now() < diagnostics_by) lcm.handleTimeout(1);
    if (i >= o.warmup) {
      if (inbox.answered) {
        latency.push_back(std::chrono::duration<double, std::micro>(inbox.at - sent).count());
        if (std::isfinite(inbox.step_us)) step.push_back(inbox.step_us);
      } else {
        ++lost;
      }
    }
    tick.tv_nsec += o.interval_us * 1000;
    while (tick.tv_nsec >= 1000000000L) {
      tick.tv_nsec -= 1000000000L;
      ++tick.tv_sec;
    }
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec > tick.tv_sec || (now.tv_sec == tick.tv_sec && now.tv_nsec > tick.tv_nsec))
      tick = now;  // late: no burst
    else clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &tick, nullptr);
  }

  const std::string doc =
      "{\"scenario\": \"" + scenario.name + "\", \"samples\": " + std::to_string(latency.size()) +
      ", \"lost\": " + std::to_string(lost) + ", \"interval_us\": " + std::to_string(o.interval_us) +
      ", \"latency_us\": " + json(percentiles(latency)) + ", \"daemon_step_us\": " + json(percentiles(step)) +
      ", \"probe\": \"" + mcbf::describe_realtime(o.realtime) + "\"}\n";
  if (o.json.empty()) {
    std::fputs(doc.c_str(), stdout);
  } else {
    std::FILE* f = std::fopen(o.json.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "mcbf-latency-probe: --json %s: %s\n", o.json.c_str(), std::strerror(errno));
      return 2;
    }
    std::fputs(doc.c_str(), f);
    std::fclose(f);
  }
  return lost > 0 ? 4 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  mcbf::Scenario scenario;
  try {
    scenario = mcbf::load_scenario(mcbf::find_scenario(o.scenario));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcbf-latency-probe: %s\n", e.what());
    return 2;
  }
  if (scenario.model == mcbf::ModelKind::kMsttr) return probe<mcbf::Msttr>(o, scenario);
  return probe<mcbf::Ssttr>(o, scenario);
}
