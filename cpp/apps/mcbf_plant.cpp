// mcbf-plant: the vehicle of a scenario as an LCM process, doing exactly what the in-process
// simulator (mcbf/sim/simulator.hpp, sharing its sim/plant.hpp) does to its plant:
//   the scenario's initial state (mcbf::initial_state with the controller's reference), RK4 at
//   simulation.substep with the command held, obstacles advanced at constant velocity and turn rate;
//   at every control period: the obstacles, then the state on MCBF_STATE. The obstacles go on
//   MCBF_OBSTACLES (obstacles_t) when every one is a disc, else all of them in the scenario's order on
//   MCBF_OBSTACLE_SHAPES (obstacle_shapes_t), so that the controller's obstacle indices are the
//   scenario's (and a run equals the in-process simulation) either way;
//   every sub-step's true state on MCBF_PLANT_TRAJECTORY (trajectory_t, one message per control
//   period, sent before the next state), so a log is judged on the same fine grid as a simulation.
//   The simulated world's realism is the simulator's too: the vehicle of [plant], the state and
//   obstacles published as [sensing] gives them (noisy, late, some control instants with none), the
//   commands carried out as [actuation] says (late, lagged); the trajectory is the truth.
// Modes:
//   lockstep  utime = simulated time [µs]; after each state it waits for the command that answers
//             it (state_seq), resending the state every --resend s, so the run is deterministic and
//             as fast as the controller (or at most one period per --pace wall seconds, so that a
//             logger on a loaded machine keeps up); it gives up after --answer-timeout s without
//             an answer. Before the first state it waits (--wait-for-controller) until the
//             controller is heard on the command channel (its watchdog speaks while no state
//             comes): a controller still starting could otherwise join the multicast group between
//             the first obstacles and the first state, and answer that state with the fail-safe.
//   realtime  utime = wall clock at the start + simulated time [µs] (the wall clock at --speed 1);
//             sub-steps paced by the wall clock (× --speed). The vehicle guards its commands as a
//             drive-by-wire unit should (controller/command_guard.hpp): each command is applied until
//             its valid_until_utime, and when no newer one has come by then the vehicle brakes by the
//             command's stop (the backup manoeuvre its filter verified) from its own state, until
//             commands come again. A controller that dies leaves the vehicle braking along that stop,
//             not driving on at the last command. --command-timeout S caps each command's validity at
//             S simulated seconds after its arrival; 0 turns the guard off (the latest valid command
//             is then applied whatever it answers).
// Ends at simulation.duration and exits 0; 2 on a bad command line or scenario, 3 when a lock-step
// answer never came, 1 on an LCM error or a signal before the end.

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "app_args.hpp"
#include "mcbf/controller/command_guard.hpp"
#include "mcbf/lcm/wire.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/sim/actuation.hpp"
#include "mcbf/sim/plant.hpp"
#include "mcbf/sim/sensing.hpp"
#include "mcbf/tracking/reference.hpp"
#include "mcbf/trajectory_t.hpp"
#include "mcbf/version.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;

int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct PlantOptions {
  std::string state_channel, obstacles_channel, obstacle_shapes_channel, command_channel, trajectory_channel;
  bool lockstep = true;
  double speed = 1.0;                 ///< realtime: simulated seconds per wall second
  double resend = 0.2;                ///< lockstep: resend an unanswered state after this [s]
  double answer_timeout = 30.0;       ///< lockstep: give up after this without an answer [s]
  double start_delay = 0.0;           ///< wait before the first message [s]
  double pace = 0.0;                  ///< lockstep: minimum wall time per control period [s]
  double wait_for_controller = 30.0;  ///< lockstep: wait this long for a first command; 0 = don't [s]
  double command_timeout = -1.0;  ///< realtime: cap a command's validity at this after its arrival [s]; 0 = no guard
  bool quiet = false;
};

/// The scenario's vehicle (mcbf::Plant on mcbf::PlantClock, as the in-process simulator runs it),
/// talking over LCM.
template <class Model>
class LcmPlant {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;

  LcmPlant(lcm::LCM& lcm, const mcbf::Scenario& s, PlantOptions o)
      : lcm_(lcm),
        s_(s),
        o_(std::move(o)),
        model_(mcbf::ScenarioModel<Model>::make(s)),
        truth_(mcbf::ScenarioModel<Model>::make_plant(s)),
        reference_(model_, mcbf::reference_config(s), s.source + ": reference"),
        clock_(s, s.safety.period > 0.0 ? s.safety.period : s.mpc.ts),  // the controller's period()
        plant_(truth_, mcbf::initial_state(s, model_, reference_), s.simulation.substep),
        sensing_(s, static_cast<int>(s.obstacles.size()), s.simulation.substep),
        actuation_(s.actuation, s.simulation.substep),
        shapes_(std::any_of(s.obstacles.begin(), s.obstacles.end(),
                            [](const mcbf::Obstacle& ob) { return !ob.is_disc(); })),
        guard_(model_, mcbf::declared_uncertainty(s.safety.uncertainty).speed) {
    steps_ = clock_.num_samples();
    period_ = s.safety.period > 0.0 ? s.safety.period : s.mpc.ts;
    guarded_ = !o_.lockstep && o_.command_timeout != 0.0;  // lock-step waits for every answer: no gap
    sub_ = lcm_.subscribe(o_.command_channel, &LcmPlant::on_command, this);
  }
  ~LcmPlant() { lcm_.unsubscribe(sub_); }

  /// Runs the scenario to its end. Returns the exit status.
  int run() {
    const int no = static_cast<int>(s_.obstacles.size());
    std::vector<mcbf::Obstacle> now(s_.obstacles);
    if (o_.start_delay > 0) std::this_thread::sleep_for(std::chrono::duration<double>(o_.start_delay));
    if (o_.lockstep && o_.wait_for_controller > 0.0) {
      const int r = await_controller();
      if (r != 0) return r;
    }
    const Clock::time_point start = Clock::now();
    const int64_t start_utime = wall_utime();
    int64_t seq = 0;
    for (int k = 0; k < steps_ && !g_stop; ++k) {
      const int64_t sim_utime = clock_.utime(k);
      const double t = clock_.time(k);  // mcbf::simulate's clock, bit for bit
      now_t_ = t;
      if (!o_.lockstep) {
        const Clock::time_point due =
            start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t / o_.speed));
        while (!g_stop && Clock::now() < due) {
          const double left = std::chrono::duration<double>(due - Clock::now()).count();
          lcm_.handleTimeout(std::max(0, static_cast<int>(std::ceil(left * 1e3))));
        }
        while (lcm_.handleTimeout(0) > 0) {
        }
      }
      // Realtime: the wall clock at the start plus the simulated time, so that with --speed != 1 the
      // controller's time base still runs with the simulation (at --speed 1 it is the wall clock).
      const int64_t utime = (o_.lockstep ? 0 : start_utime) + sim_utime;
      for (int j = 0; j < no; ++j) now[j] = s_.obstacles[j].advanced(t);
      sensing_.record(k, plant_.state());
      if (clock_.is_control_instant(k)) {
        flush_trajectory();
        if (o_.lockstep && o_.pace > 0.0 && k > 0) {
          const Clock::time_point due =
              last_period_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.pace));
          std::this_thread::sleep_until(due);
        }
        last_period_ = Clock::now();
        // What the controller is given ([sensing]): nothing at a lost measurement (the last command stays).
        State seen_x = plant_.state();
        mcbf::ObstacleView seen{now.data(), no};
        const bool measured = sensing_.exact() || sensing_.measure(k, t, seen_x, seen);
        if (measured) {
          write_obstacles(utime, seen);
          publish_obstacles();
          mcbf::lcm_io::write_state<Model>(utime, seq, seen_x, state_msg_);
          lcm_.publish(o_.state_channel, &state_msg_);
          if (o_.lockstep) {
            const int r = await_answer(seq, utime);
            if (r != 0) return r;
          }
          ++seq;
        }
      }
      now_utime_ = utime;
      plant_.apply(actuation_.step(k, guarded(utime)));
      add_sample(utime, k, plant_.state());
      if (k + 1 < steps_) plant_.advance();
    }
    flush_trajectory();
    if (g_stop) {
      if (!o_.quiet) std::fprintf(stderr, "mcbf-plant: stopped by a signal before the end\n");
      return 1;
    }
    if (!o_.quiet)
      std::fprintf(stderr,
                   "mcbf-plant: %s done: %d sub-steps, %lld states, %d commands applied, %d rejected, "
                   "%d stops of a lapsed command, %.2f s wall\n",
                   s_.name.c_str(), steps_, static_cast<long long>(seq), applied_, rejected_, stops_,
                   std::chrono::duration<double>(Clock::now() - start).count());
    return 0;
  }

 private:
  void write_obstacles(int64_t utime, mcbf::ObstacleView seen) {
    if (shapes_) mcbf::lcm_io::write_obstacle_shapes(utime, seen.data, seen.count, shapes_msg_);
    else mcbf::lcm_io::write_obstacles(utime, seen.data, seen.count, obstacles_msg_);
  }
  void publish_obstacles() {
    if (shapes_) lcm_.publish(o_.obstacle_shapes_channel, &shapes_msg_);
    else lcm_.publish(o_.obstacles_channel, &obstacles_msg_);
  }

  void add_sample(int64_t utime, int k, const State& x) {
    if (trajectory_.num_samples == 0) {
      trajectory_.utime = utime;
      trajectory_.first_index = k;
      trajectory_.model = mcbf::lcm_io::model_code<Model>();
      trajectory_.nx = Model::kNx;
      trajectory_.sample_utime.clear();
      trajectory_.x.clear();
    }
    trajectory_.sample_utime.push_back(utime);
    trajectory_.x.emplace_back(x.data(), x.data() + Model::kNx);
    ++trajectory_.num_samples;
  }

  void flush_trajectory() {
    if (trajectory_.num_samples == 0) return;
    if (!o_.trajectory_channel.empty()) lcm_.publish(o_.trajectory_channel, &trajectory_);
    trajectory_.num_samples = 0;
  }

  /// Lock-step, before the first state: handles messages until any command arrives (the controller
  /// has joined the group, so it will see the obstacles and the state that follow), or gives up.
  int await_controller() {
    const Clock::time_point first = Clock::now();
    while (!heard_controller_ && !g_stop) {
      const double left = o_.wait_for_controller - std::chrono::duration<double>(Clock::now() - first).count();
      if (left <= 0.0) {
        std::fprintf(stderr,
                     "mcbf-plant: no command on %s within %.1f s (--wait-for-controller): is mcbf-controller "
                     "running on this LCM URL?\n",
                     o_.command_channel.c_str(), o_.wait_for_controller);
        return 3;
      }
      lcm_.handleTimeout(std::max(1, static_cast<int>(std::ceil(std::min(left, 0.1) * 1e3))));
    }
    return g_stop ? 1 : 0;
  }

  /// Lock-step: handles messages until the command answering `seq` has been applied.
  int await_answer(int64_t seq, int64_t utime) {
    awaited_ = seq;
    answered_ = false;
    const Clock::time_point first = Clock::now();
    Clock::time_point sent = first;
    while (!answered_ && !g_stop) {
      const double since = std::chrono::duration<double>(Clock::now() - sent).count();
      if (since >= o_.resend) {
        if (std::chrono::duration<double>(Clock::now() - first).count() > o_.answer_timeout) {
          std::fprintf(stderr, "mcbf-plant: no command answered state %lld (t = %.3f s) within %.1f s: giving up\n",
                       static_cast<long long>(seq), utime * 1e-6, o_.answer_timeout);
          return 3;
        }
        publish_obstacles();  // the same messages again
        lcm_.publish(o_.state_channel, &state_msg_);
        sent = Clock::now();
        continue;
      }
      lcm_.handleTimeout(std::max(1, static_cast<int>(std::ceil((o_.resend - since) * 1e3))));
    }
    return g_stop ? 1 : 0;
  }

  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    mcbf::lcm_io::RejectionDetail detail;
    if (!mcbf::lcm_io::decode(rbuf->data, static_cast<int>(rbuf->data_size), command_msg_, &detail)) {
      reject("decode_failure", detail.text);
      return;
    }
    heard_controller_ = true;
    if (o_.lockstep && (awaited_ < 0 || answered_ || command_msg_.state_seq != awaited_))
      return;  // not the answer we wait for
    mcbf::GuardedCommand<Model> c;
    const mcbf::lcm_io::Rejection why = mcbf::lcm_io::read_guarded_command<Model>(command_msg_, c, &detail);
    if (why != mcbf::lcm_io::Rejection::kNone) {
      reject(mcbf::lcm_io::to_string(why), detail.text);
      if (o_.lockstep) answered_ = true;  // answered, but unusable: the previous input stays applied
      return;
    }
    if (guarded_) {
      if (o_.command_timeout > 0.0)
        c.valid_until = std::min<int64_t>(c.valid_until, now_utime_ + std::llround(o_.command_timeout * 1e6));
      const bool was_stopping = guard_.stopping();
      if (!guard_.receive(c)) return;  // overtaken on the way, or a watchdog command: the stop held goes on
      if (was_stopping && !o_.quiet)
        std::fprintf(stderr, "mcbf-plant: commands again at t = %.2f s: the stop ends\n", now_t_);
    }
    command_ = c.u;  // carried out from the next sub-step on, as [actuation] says
    ++applied_;
    answered_ = true;
  }

  /// The input to carry out at `utime`: the last command (lock-step, or the guard off), else what the
  /// guard says: the command until it lapses, then its stop from the vehicle's own state.
  const Input& guarded(int64_t utime) {
    if (!guarded_) return command_;
    const bool was_stopping = guard_.stopping();
    const Input& u = guard_.input(utime, plant_.state());
    if (guard_.stopping() && !was_stopping) {
      ++stops_;
      if (!o_.quiet)
        std::fprintf(stderr, "mcbf-plant: no newer command at t = %.2f s: braking by its stop (%s)\n", now_t_,
                     mcbf::to_string(guard_.command().stop));
    }
    return u;
  }

  void reject(const char* why, const char* detail) {
    ++rejected_;
    if (!o_.quiet)
      std::fprintf(stderr, "mcbf-plant: rejected a command (%s: %s); the previous input stays applied\n", why, detail);
  }

  lcm::LCM& lcm_;
  const mcbf::Scenario& s_;
  PlantOptions o_;
  Model model_;  // the controller's: its reference gives the initial state
  Model truth_;  // the simulated vehicle ([plant])
  mcbf::Reference<Model> reference_;
  mcbf::PlantClock clock_;
  mcbf::Plant<Model> plant_;  // before the first command: zero input (the simulator's too)
  mcbf::Sensing<Model> sensing_;
  mcbf::Actuation<Model> actuation_;
  Input command_ = Input::Zero();  // the last valid command received
  lcm::Subscription* sub_ = nullptr;
  int steps_ = 1;
  mcbf::state_t state_msg_{};
  mcbf::trajectory_t trajectory_{};
  Clock::time_point last_period_{};
  bool shapes_;  // a scenario with any obstacle that is not a disc: every obstacle on the shapes channel
  mcbf::obstacles_t obstacles_msg_{};
  mcbf::obstacle_shapes_t shapes_msg_{};
  mcbf::command_t command_msg_{};
  int64_t awaited_ = -1;
  bool answered_ = false;
  bool heard_controller_ = false;
  int applied_ = 0, rejected_ = 0;
  // The vehicle's guard of its commands (realtime).
  double period_ = 0.2;
  double now_t_ = 0.0;     ///< simulated time now [s]
  int64_t now_utime_ = 0;  ///< the same on the state stream's clock [µs]
  bool guarded_ = false;
  mcbf::CommandGuard<Model> guard_;
  int stops_ = 0;  ///< commands that lapsed with no newer one: the vehicle braked by their stop
};

}  // namespace

int main(int argc, char** argv) {
  namespace io = mcbf::lcm_io;
  mcbf::apps::Args args("mcbf-plant",
                        "The vehicle of a scenario, simulated exactly as the in-process simulator does, over LCM.\n"
                        "Publishes obstacles and state every control period, every sub-step's true state on the\n"
                        "plant channel, and applies the commands it receives. Ends at simulation.duration.");
  mcbf::apps::declare_leading_options(args);
  args.option("mode", "lockstep|realtime", "lockstep: wait for each answer; realtime: paced by the wall clock",
              "realtime");
  args.option("speed", "X", "realtime: simulated seconds per wall-clock second", "1");
  args.option("resend", "S", "lockstep: resend an unanswered state after S seconds", "0.2");
  args.option("answer-timeout", "S", "lockstep: give up (exit 3) after S seconds without an answer", "30");
  args.option("start-delay", "S", "wait S seconds before the first message (let subscribers start)", "0");
  args.option("pace", "S", "lockstep: at most one control period per S wall-clock seconds", "0");
  args.option("wait-for-controller", "S",
              "lockstep: before the first state, wait up to S s for a command from mcbf-controller "
              "(exit 3 if none; 0 = do not wait)",
              "30");
  args.option("command-timeout", "S",
              "realtime: apply each command until its own valid_until_utime and at most S simulated seconds "
              "after its arrival, then brake by its stop (default -1: the command's validity alone; 0 = no "
              "guard: keep the last command)",
              "-1");
  args.option("state-channel", "NAME", "state_t output (every control period)", io::kStateChannel);
  args.option("obstacles-channel", "NAME", "obstacles_t output (every control period; when every obstacle is a disc)",
              io::kObstaclesChannel);
  args.option("obstacle-shapes-channel", "NAME",
              "obstacle_shapes_t output (every control period; when any obstacle is not a disc)",
              io::kObstacleShapesChannel);
  args.option("command-channel", "NAME", "command_t input", io::kCommandChannel);
  args.option("trajectory-channel", "NAME", "trajectory_t output: every sub-step's true state ('' = none)",
              io::kTrajectoryChannel);
  mcbf::apps::declare_trailing_options(args);

  mcbf::apps::CommonOptions common;
  const mcbf::Scenario& scenario = common.scenario;
  PlantOptions o;
  try {
    if (!mcbf::apps::parse_common(args, argc, argv, "mcbf-plant", common)) return 0;
    const std::string mode = args.str("mode");
    if (mode != "lockstep" && mode != "realtime")
      throw std::invalid_argument("--mode = '" + mode + "': expected lockstep or realtime");
    o.lockstep = mode == "lockstep";
    o.speed = args.number("speed");
    o.resend = args.number("resend");
    o.answer_timeout = args.number("answer-timeout");
    o.start_delay = args.number("start-delay");
    if (!(o.speed > 0)) throw std::invalid_argument("--speed: expected a number > 0");
    if (!(o.resend > 0)) throw std::invalid_argument("--resend: expected a number > 0");
    o.state_channel = args.str("state-channel");
    o.obstacles_channel = args.str("obstacles-channel");
    o.obstacle_shapes_channel = args.str("obstacle-shapes-channel");
    o.command_channel = args.str("command-channel");
    o.trajectory_channel = args.str("trajectory-channel");
    o.pace = args.number("pace");
    o.wait_for_controller = args.number("wait-for-controller");
    if (!(o.wait_for_controller >= 0 && std::isfinite(o.wait_for_controller)))
      throw std::invalid_argument("--wait-for-controller = " + args.str("wait-for-controller") +
                                  ": expected a finite number >= 0");
    o.command_timeout = args.number("command-timeout");
    if (!std::isfinite(o.command_timeout))
      throw std::invalid_argument("--command-timeout = " + args.str("command-timeout") + ": expected a finite number");
    o.quiet = common.quiet;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcbf-plant: %s\n", e.what());
    return 2;
  }
  // The boxes it simulates and judges, and the covering a controller of this scenario keeps clear.
  if (!o.quiet)
    std::fprintf(stderr, "mcbf-plant: %s: %s\n", scenario.name.c_str(),
                 mcbf::covering_summary(scenario, scenario.safety.scheme).c_str());
  lcm::LCM lcm(common.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mcbf-plant: cannot open LCM (%s)\n", common.url.empty() ? "default URL" : common.url.c_str());
    return 1;
  }
  mcbf::apps::on_stop_signals(on_signal);
  try {
    if (scenario.model == mcbf::ModelKind::kMsttr) {
      LcmPlant<mcbf::Msttr> plant(lcm, scenario, o);
      return plant.run();
    }
    LcmPlant<mcbf::Ssttr> plant(lcm, scenario, o);
    return plant.run();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mcbf-plant: %s\n", e.what());
    return 2;
  }
}
