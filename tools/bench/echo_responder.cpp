// mcbf-echo: the floor under an LCM round trip to mcbf-controller on this machine. It answers every
// state exactly as the daemon's transport does, without the control work: it decodes and checks the
// state (and the obstacles) and publishes a command and a diagnostics message of the daemon's own
// sizes (filled once at start-up by one controller step on the scenario's first state), with the
// state's seq and utime, on the daemon's channels. Same LCM types, same real-time options
// (mcbf/realtime.hpp), run in the same network namespace by `mcbf bench`: what it measures is what
// the machine's network path and wake-ups cost, against which the daemon's latency is judged.
//
//   mcbf-echo --scenario NAME [--lcm-url URL] [--cpu N] [--rt-priority P] [--lock-memory]
//
// Before the first state it sends a command with state_seq = −1 every 0.1 s, as the daemon's
// watchdog does. Runs until SIGINT/SIGTERM; exits 0 then, 2 on a bad command line or scenario, 1 if LCM cannot be
// used, 3 if the real-time options cannot be applied.
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mcbf/controller.hpp"
#include "mcbf/lcm/wire.hpp"
#include "mcbf/realtime.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/scenario/search.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* const kUsage =
    "usage: mcbf-echo --scenario NAME|PATH [--lcm-url URL] [--cpu N] [--rt-priority P] [--lock-memory]\n";

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "mcbf-echo: %s\n%s", what.c_str(), kUsage);
  std::exit(2);
}

long integer(const std::string& name, const char* v, long lo) {
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (end == v || *end != '\0' || x < lo)
    usage_error(name + " = '" + v + "': expected an integer >= " + std::to_string(lo));
  return x;
}

template <class Model>
class Echo {
 public:
  Echo(lcm::LCM& lcm, const mcbf::Scenario& scenario) : lcm_(lcm) {
    // The daemon's messages at their real sizes: one step of the scenario's controller.
    mcbf::Controller<Model> controller(scenario);
    const mcbf::Command<Model>& c =
        controller.step(0.0, controller.initial_state(),
                        mcbf::ObstacleView{scenario.obstacles.data(), static_cast<int>(scenario.obstacles.size())});
    mcbf::lcm_io::write_command(c, 0, 0, 0, 0, command_);
    mcbf::lcm_io::DiagnosticsWriter writer(decltype(controller)::Filter::kMaxBarriers);
    writer.write(c, controller.filter(), controller.filter_result(), true, 0, 0, 0, diagnostics_);
    diagnostics_.scenario = scenario.name;
    diagnostics_.model = Model::kName;
    diagnostics_.step_time_us = 0.0;  // no control work
    obstacles_.resize(8 * mcbf::kObstacleCapacity);
    buffer_.resize(1 << 16);
    lcm_.subscribe(mcbf::lcm_io::kStateChannel, &Echo::on_state, this);
    lcm_.subscribe(mcbf::lcm_io::kObstaclesChannel, &Echo::on_obstacles, this);
  }
  long answered() const { return answered_; }
  /// Before the first state, as the daemon's watchdog does: a command with state_seq = −1 (the
  /// vehicle's side waits for it to know a responder is listening).
  void announce() {
    command_.state_seq = diagnostics_.state_seq = -1;
    command_.state_utime = diagnostics_.state_utime = -1;
    send(mcbf::lcm_io::kCommandChannel, command_);
    send(mcbf::lcm_io::kDiagnosticsChannel, diagnostics_);
  }

 private:
  void on_state(const lcm::ReceiveBuffer* rb, const std::string&) {
    typename Model::State x;
    if (!mcbf::lcm_io::decode(rb->data, static_cast<int>(rb->data_size), state_) ||
        mcbf::lcm_io::read_state<Model>(state_, x) != mcbf::lcm_io::Rejection::kNone)
      return;
    command_.state_seq = diagnostics_.state_seq = state_.seq;
    command_.state_utime = diagnostics_.state_utime = state_.utime;
    send(mcbf::lcm_io::kCommandChannel, command_);
    send(mcbf::lcm_io::kDiagnosticsChannel, diagnostics_);
    ++answered_;
  }
  void on_obstacles(const lcm::ReceiveBuffer* rb, const std::string&) {
    int n = 0;
    if (mcbf::lcm_io::decode(rb->data, static_cast<int>(rb->data_size), obstacles_msg_))
      mcbf::lcm_io::read_obstacles(obstacles_msg_, obstacles_.data(), static_cast<int>(obstacles_.size()), n);
  }
  template <class Msg>
  void send(const char* channel, const Msg& msg) {
    const int n = msg.getEncodedSize();
    buffer_.resize(static_cast<std::size_t>(n));
    msg.encode(buffer_.data(), 0, n);
    lcm_.publish(channel, buffer_.data(), static_cast<unsigned int>(n));
  }

  lcm::LCM& lcm_;
  mcbf::state_t state_{};
  mcbf::obstacles_t obstacles_msg_{};
  mcbf::command_t command_{};
  mcbf::diagnostics_t diagnostics_{};
  std::vector<mcbf::Obstacle> obstacles_;
  std::vector<uint8_t> buffer_;
  long answered_ = 0;
};

template <class Model>
int run(lcm::LCM& lcm, const mcbf::Scenario& scenario, const mcbf::RealtimeOptions& realtime) {
  Echo<Model> echo(lcm, scenario);
  const mcbf::RealtimeOutcome rt = mcbf::apply_realtime(realtime);
  if (!rt.ok) {
    std::fprintf(stderr, "mcbf-echo: %s\n", rt.error.c_str());
    return 3;
  }
  while (!g_stop) {
    if (echo.answered() == 0) echo.announce();
    if (lcm.handleTimeout(100) < 0 && errno != EINTR) {
      std::fprintf(stderr, "mcbf-echo: LCM error while handling messages\n");
      return 1;
    }
  }
  std::fprintf(stderr, "mcbf-echo: stopped: %ld states answered\n", echo.answered());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_name, url;
  mcbf::RealtimeOptions realtime;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (a == "--lock-memory") {
      realtime.lock_memory = true;
      continue;
    }
    if (i + 1 >= argc) usage_error(a + ": " + (a.rfind("--", 0) == 0 ? "missing value" : "unknown argument"));
    const char* v = argv[++i];
    if (a == "--scenario") scenario_name = v;
    else if (a == "--lcm-url") url = v;
    else if (a == "--cpu") realtime.cpu = static_cast<int>(integer(a, v, 0));
    else if (a == "--rt-priority") realtime.fifo_priority = static_cast<int>(integer(a, v, 1));
    else usage_error(a + ": unknown option");
  }
  if (scenario_name.empty()) usage_error("--scenario is required");
  mcbf::Scenario scenario;
  try {
    scenario = mcbf::load_scenario(mcbf::find_scenario(scenario_name));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcbf-echo: %s\n", e.what());
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mcbf-echo: cannot open LCM (%s)\n", url.empty() ? "default URL" : url.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (scenario.model == mcbf::ModelKind::kMsttr) return run<mcbf::Msttr>(lcm, scenario, realtime);
  return run<mcbf::Ssttr>(lcm, scenario, realtime);
}
