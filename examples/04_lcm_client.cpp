// 04 — what a vehicle's software does with the mcbf-controller daemon over LCM: publish the
// obstacles it sees (obstacles_t on MCBF_OBSTACLES) and its measured state (state_t on MCBF_STATE),
// and apply the command_t that answers that state (MCBF_COMMAND, matched by state_seq).
//
// On a vehicle the daemon is its own process, `mcbf-controller --scenario turn90`, on the default LCM
// URL. Here the same daemon (mcbf::ControllerDaemon, which mcbf-controller runs) lives in this
// process on memq://, LCM's in-process transport, so that the example needs no network; the vehicle's
// side of the code is the same either way. Twin: 04_lcm_client.py (which starts the real daemon).

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>

#include <mcbf/lcm/daemon.hpp>  // the daemon; the vehicle's side needs only <mcbf/state_t.hpp> and the other messages
#include <mcbf/mcbf.hpp>

namespace {

/// The vehicle's receiving side: the last command, checked before it is trusted.
struct CommandInbox {
  mcbf::command_t command;
  bool received = false;
  void on_command(const lcm::ReceiveBuffer* buffer, const std::string& /*channel*/) {
    // lcm_io::decode checks every count and length against the bytes first: lcm-gen's own decode
    // trusts them, and a corrupt message on the channel could make it allocate gigabytes.
    mcbf::command_t m;
    if (!mcbf::lcm_io::decode(buffer->data, static_cast<int>(buffer->data_size), m)) return;
    command = m;
    received = true;
  }
};

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int main() try {
  lcm::LCM lcm("memq://");
  const mcbf::Scenario scenario = mcbf::load_scenario("turn90");
  std::printf("scenario: %s\n", scenario.source.c_str());

  // The daemon's side (mcbf-controller): subscribes to the state and obstacles, answers every state.
  mcbf::DaemonOptions options;  // mcbf-controller's defaults: the channels above, 0.5 s watchdog
  options.quiet = true;
  mcbf::ControllerDaemon<mcbf::Msttr> daemon(lcm, scenario, scenario.safety.scheme, options, monotonic_s, wall_utime);

  // The vehicle's side.
  CommandInbox inbox;
  lcm.subscribe(mcbf::lcm_io::kCommandChannel, &CommandInbox::on_command, &inbox);
  // The vehicle itself: the model integrated with RK4, starting where the scenario's path starts.
  const mcbf::Msttr plant(scenario.vehicle);
  mcbf::Msttr::State x = daemon.controller().initial_state();
  mcbf::obstacles_t seen;
  seen.count = static_cast<int32_t>(scenario.obstacles.size());
  for (const mcbf::Obstacle& o : scenario.obstacles) {
    seen.x.push_back(o.x);
    seen.y.push_back(o.y);
    seen.radius.push_back(o.radius);
    seen.vx.push_back(o.vx);
    seen.vy.push_back(o.vy);
    seen.position_error.push_back(o.position_error);  // how well it is known [m]; negative: the default
    seen.radius_error.push_back(o.radius_error);
  }

  const double period = daemon.controller().period();  // how often the vehicle sends its state [s]
  const int steps = static_cast<int>(std::lround(scenario.simulation.duration / period));
  const int substeps = 20;
  double closest = std::numeric_limits<double>::infinity();
  int unusual = 0;
  for (int64_t seq = 0; seq < steps; ++seq) {
    // Time stamps in µs; this vehicle is simulated, so its clock is the simulated time.
    const int64_t utime = std::llround(seq * period * 1e6);
    seen.utime = utime;  // where the discs are at this time (they do not move here)
    lcm.publish(mcbf::lcm_io::kObstaclesChannel, &seen);
    mcbf::state_t state;
    state.utime = utime;
    state.seq = seq;  // the command that answers this state echoes it
    state.model = 0;  // MSTTR (1: SSTTR)
    state.nx = mcbf::Msttr::kNx;
    state.x.assign(x.data(), x.data() + x.size());
    lcm.publish(mcbf::lcm_io::kStateChannel, &state);

    // Wait for the answer to this state; a watchdog command (state_seq = -1) is not one. Over UDP
    // this is lcm.handleTimeout() on the vehicle's own LCM; here the daemon's spin does both sides.
    inbox.received = false;
    for (int i = 0; i < 100 && !(inbox.received && inbox.command.state_seq == seq); ++i) daemon.spin_once(0.0);
    if (!(inbox.received && inbox.command.state_seq == seq)) {
      std::fprintf(stderr, "04_lcm_client: no command answered state %lld\n", static_cast<long long>(seq));
      return 1;
    }
    mcbf::Msttr::Input u;
    if (mcbf::lcm_io::read_command<mcbf::Msttr>(inbox.command, u) != mcbf::lcm_io::Rejection::kNone) {
      std::fprintf(stderr, "04_lcm_client: the command for state %lld is malformed\n", static_cast<long long>(seq));
      return 1;
    }
    if (inbox.command.status != 0) ++unusual;
    if (seq % 25 == 0)
      std::printf("t = %4.1f s  tractor at (%6.2f, %6.2f) m, v = %4.2f m/s, command %s\n", utime / 1e6, x[0], x[1],
                  x[2], inbox.command.status_text.c_str());
    for (int i = 0; i < substeps; ++i) {
      x = mcbf::rk4_step(plant, x, u, period / substeps);
      closest = std::min(
          closest, mcbf::min_clearance(plant, x, mcbf::ObstacleView{scenario.obstacles.data(), seen.count}).distance);
    }
  }

  const mcbf::DaemonCounters& counters = daemon.counters();
  std::printf(
      "end: tractor at (%.2f, %.2f) m, v = %.2f m/s; closest approach %.2f m; %d states answered, %d "
      "commands not ok, %d messages rejected\n",
      x[0], x[1], x[2], closest, counters.states, unusual, counters.rejected);

  // What "it worked" means here: every state was answered, no body touched an obstacle, and the
  // vehicle stopped at the end of the path, (38, 48) m.
  if (!(counters.states == steps && counters.rejected == 0 && closest > 0.0 && std::abs(x[0] - 38.0) < 1.0 &&
        std::abs(x[1] - 48.0) < 1.0 && std::abs(x[2]) < 0.1)) {
    std::fprintf(stderr, "04_lcm_client: unexpected result\n");
    return 1;
  }
  return 0;
} catch (const std::exception& e) {  // a scenario that cannot be read, or does not fit the controller
  std::fprintf(stderr, "04_lcm_client: %s\n", e.what());
  return 2;
}
