// mcbf-controller: the safety layer as an LCM daemon. Subscribes to the vehicle's state and the
// obstacles (discs on MCBF_OBSTACLES, every shape on MCBF_OBSTACLE_SHAPES), answers each state with a command
// (MCBF_COMMAND) and a diagnostics message (MCBF_DIAGNOSTICS); watchdog, validation and time base in
// mcbf/lcm/daemon.hpp; --cpu, --rt-priority,
// --lock-memory in mcbf/realtime.hpp. Exits 0 on SIGINT/SIGTERM, 2 on a bad command line or scenario,
// 1 if LCM cannot be used, 3 if the real-time options cannot be applied (no privilege, no such core).

#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include "app_args.hpp"
#include "mcbf/lcm/daemon.hpp"
#include "mcbf/realtime.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/version.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

template <class Model>
int run(lcm::LCM& lcm, const mcbf::Scenario& scenario, mcbf::SafetyScheme scheme, const mcbf::DaemonOptions& options,
        const mcbf::RealtimeOptions& realtime) {
  mcbf::ControllerDaemon<Model> daemon(lcm, scenario, scheme, options, monotonic_s, wall_utime);
  // After the daemon exists (everything it allocates is allocated), before the first message.
  const mcbf::RealtimeOutcome rt = mcbf::apply_realtime(realtime);
  if (!rt.ok) {
    std::fprintf(stderr, "mcbf-controller: %s\n", rt.error.c_str());
    return 3;
  }
  if (!options.quiet)
    std::fprintf(
        stderr,
        "mcbf-controller: %s, %s %s, period %.3f s, watchdog %.3f s; %s -> %s, %s; obstacles on %s and %s; %s; "
        "look-ahead %s\n",
        scenario.name.c_str(), Model::kName, mcbf::to_string(scheme), daemon.controller().period(), options.timeout,
        options.state_channel.c_str(), options.command_channel.c_str(), options.diagnostics_channel.c_str(),
        options.obstacles_channel.c_str(), options.obstacle_shapes_channel.c_str(),
        mcbf::describe_realtime(realtime).c_str(),
        daemon.planner_threaded()                 ? "on its own thread"
        : daemon.controller().deferred_planning() ? "after each command"
                                                  : "inside the step");
  // What keeps each body clear: a user must see it if the discs are not the ones they meant.
  if (!options.quiet) std::fprintf(stderr, "mcbf-controller: %s\n", mcbf::covering_summary(scenario, scheme).c_str());
  while (!g_stop) {
    if (!daemon.spin_once(0.1)) {
      std::fprintf(stderr, "mcbf-controller: LCM error while handling messages\n");
      return 1;
    }
  }
  const mcbf::DaemonCounters& c = daemon.counters();
  if (!options.quiet)
    std::fprintf(stderr,
                 "mcbf-controller: stopped: %d states answered, %d resent, %d fail-safe (watchdog), %d stale-obstacle, "
                 "%d rejected, %d restarts\n",
                 c.states, c.duplicates, c.fail_safe_commands, c.stale_obstacle_commands, c.rejected, c.restarts);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mcbf::apps::Args args("mcbf-controller",
                        "The mcbf safety layer (reference + LTV-MPC + multi-CBF safety filter) as an LCM daemon.\n"
                        "Answers every state message with a command and a diagnostics message. Watchdog: with no\n"
                        "state for longer than --timeout, the fail-safe command (brake to a stop, steering held;\n"
                        "status stale_state, state_seq = -1) is sent at every control period until state returns.\n"
                        "Malformed or out-of-range messages are rejected, counted (diagnostics) and logged.");
  mcbf::apps::declare_leading_options(args);
  args.option("scheme", "multi-cbf|ecbf|none", "safety scheme (default: the scenario's)");
  args.option("state-channel", "NAME", "state_t input", mcbf::lcm_io::kStateChannel);
  args.option("obstacles-channel", "NAME", "obstacles_t input (discs)", mcbf::lcm_io::kObstaclesChannel);
  args.option("obstacle-shapes-channel", "NAME", "obstacle_shapes_t input (every shape)",
              mcbf::lcm_io::kObstacleShapesChannel);
  args.option("command-channel", "NAME", "command_t output", mcbf::lcm_io::kCommandChannel);
  args.option("diagnostics-channel", "NAME", "diagnostics_t output", mcbf::lcm_io::kDiagnosticsChannel);
  args.option("timeout", "S", "watchdog: no state for longer than this -> fail-safe command [s]", "0.5");
  args.option("obstacle-timeout", "S",
              "answer with the fail-safe command when the obstacles are older than this at the state's time, or "
              "none were received; 0 = never [s]",
              "1.0");
  args.option("command-grace", "S",
              "a command answering a state at t may be applied until t + period + S (command_t.valid_until_utime; "
              "then the vehicle brakes by its stop): S bridges the next command's latency [s]",
              "0.02");
  args.option("t0-utime", "US", "time base: t = (utime - US) / 1e6 (default: the first state's utime)");
  args.option("cpu", "N", "pin the daemon to core N");
  args.option("rt-priority", "P", "run under SCHED_FIFO at priority P (1..99; root or CAP_SYS_NICE)");
  args.option("lock-memory", "", "mlockall and prefault stack and heap at start-up (root or CAP_IPC_LOCK)", "", true);
  args.option("planner", "thread|after-command",
              "where the look-ahead (detour.deferred) runs: on a thread of its own below the step, or on the "
              "daemon's thread after each command (deterministic: a lock-step plant)",
              "thread");
  args.option("planner-cpu", "N", "pin the planner thread to core N");
  mcbf::apps::declare_trailing_options(args);

  mcbf::apps::CommonOptions common;
  mcbf::Scenario& scenario = common.scenario;
  mcbf::SafetyScheme scheme{};
  mcbf::DaemonOptions options;
  mcbf::RealtimeOptions realtime;
  try {
    if (!mcbf::apps::parse_common(args, argc, argv, "mcbf-controller", common)) return 0;
    scheme = scenario.safety.scheme;
    if (args.has("scheme") && !mcbf::from_string(args.str("scheme"), scheme))
      throw std::invalid_argument("--scheme = '" + args.str("scheme") + "': expected multi-cbf, ecbf or none");
    options.state_channel = args.str("state-channel");
    options.obstacles_channel = args.str("obstacles-channel");
    options.obstacle_shapes_channel = args.str("obstacle-shapes-channel");
    options.command_channel = args.str("command-channel");
    options.diagnostics_channel = args.str("diagnostics-channel");
    options.timeout = args.number("timeout");
    options.obstacle_timeout = args.number("obstacle-timeout");
    options.command_grace = args.number("command-grace");
    if (!(options.command_grace >= 0.0 && options.command_grace < 10.0))
      throw std::invalid_argument("--command-grace = " + args.str("command-grace") + ": expected 0 <= S < 10 seconds");
    if (args.has("t0-utime")) {
      options.fixed_t0 = true;
      options.t0_utime = args.integer("t0-utime");
    }
    options.quiet = common.quiet;
    if (args.has("cpu")) {
      realtime.cpu = static_cast<int>(args.integer("cpu"));
      if (realtime.cpu < 0) throw std::invalid_argument("--cpu = " + args.str("cpu") + ": expected a core number >= 0");
    }
    if (args.has("rt-priority")) {
      const int64_t p = args.integer("rt-priority");
      if (p < 1 || p > 99)
        throw std::invalid_argument("--rt-priority = " + args.str("rt-priority") + ": expected 1..99");
      realtime.fifo_priority = static_cast<int>(p);
    }
    realtime.lock_memory = args.flag("lock-memory");
    const std::string planner = args.str("planner");
    if (planner != "thread" && planner != "after-command")
      throw std::invalid_argument("--planner = '" + planner + "': expected thread or after-command");
    options.planner_thread = planner == "thread";
    if (args.has("planner-cpu")) {
      options.planner_cpu = static_cast<int>(args.integer("planner-cpu"));
      const long cores = sysconf(_SC_NPROCESSORS_CONF);
      if (options.planner_cpu < 0 || options.planner_cpu >= cores)
        throw std::invalid_argument("--planner-cpu = " + args.str("planner-cpu") + ": expected a core number 0.." +
                                    std::to_string(cores - 1));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcbf-controller: %s\n", e.what());
    return 2;
  }

  lcm::LCM lcm(common.url);  // "" = LCM_DEFAULT_URL, else LCM's default
  if (!lcm.good()) {
    std::fprintf(stderr, "mcbf-controller: cannot open LCM (%s)\n",
                 common.url.empty() ? "default URL" : common.url.c_str());
    return 1;
  }
  mcbf::apps::on_stop_signals(on_signal);
  try {
    if (scenario.model == mcbf::ModelKind::kMsttr) return run<mcbf::Msttr>(lcm, scenario, scheme, options, realtime);
    return run<mcbf::Ssttr>(lcm, scenario, scheme, options, realtime);
  } catch (const std::invalid_argument& e) {  // the scenario does not fit the controller
    std::fprintf(stderr, "mcbf-controller: %s\n", e.what());
    return 2;
  }
}
