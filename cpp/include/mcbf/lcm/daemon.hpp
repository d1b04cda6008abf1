#pragma once
// The controller daemon's core, independent of main(): an mcbf::Controller behind LCM. It answers
// every accepted state message with one command and one diagnostics message, runs the watchdog,
// and rejects (counts, logs) malformed messages while staying up. The clock is injected so that the
// tests drive it over memq:// without sleeping.
//
// Time base: t = (utime − t0) / 1e6 with t0 the utime of the first accepted state (or a fixed
// --t0-utime). A state stream that goes backwards (seq or utime decreasing: the vehicle or the plant
// restarted) resets the controller and, unless t0 is fixed, re-bases t0 on that state.
// Watchdog: no accepted state for longer than `timeout` → the fail-safe command (status stale_state,
// state_seq = −1; status waiting before the first state ever arrived) at every control period until
// a state arrives; the controller is then reset (its
// warm starts and held nominal input are stale) and answers that state normally.
// Obstacles: discs on the obstacles channel (obstacles_t), shapes of every kind on the shapes
// channel (obstacle_shapes_t); a sender may use either or both. Each accepted message replaces the
// list of its own channel; a state is answered with the union (the discs, then the shapes), each
// obstacle moved at its constant velocity and turn rate to the state's time. With
// obstacle_timeout > 0, a state is answered with the fail-safe command (stale_state) when neither
// channel has delivered a message, or when a channel that has is older than obstacle_timeout (in
// message time): the controller does not drive on perception it no longer has.
// A state repeated exactly (same seq and utime: a lock-step plant resending) gets the same
// command again; the controller is not stepped twice.
// The look-ahead (detour.deferred, the default): with planner_thread, on a thread of its own (nice
// 10, so below the step whatever its scheduling; pinned with planner_cpu), woken by a semaphore
// after each command is published; the step and it exchange through the controller's wait-free
// slots (controller/lookahead.hpp), so receiving, stepping and publishing never wait for it.
// Without planner_thread (a lock-step plant: every run deterministic, the same as in-process), it
// runs on the daemon's thread right after the command is published.

#include <pthread.h>
#include <sched.h>
#include <semaphore.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <array>
#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mcbf/controller.hpp"
#include "mcbf/lcm/watchdog.hpp"
#include "mcbf/lcm/wire.hpp"

namespace mcbf {

/// Options of the daemon (the command line of mcbf-controller).
struct DaemonOptions {
  std::string state_channel = lcm_io::kStateChannel;
  std::string obstacles_channel = lcm_io::kObstaclesChannel;
  std::string obstacle_shapes_channel = lcm_io::kObstacleShapesChannel;
  std::string command_channel = lcm_io::kCommandChannel;
  std::string diagnostics_channel = lcm_io::kDiagnosticsChannel;
  double timeout = 0.5;           ///< watchdog [s]
  double obstacle_timeout = 1.0;  ///< max age of the obstacles at a state's time [s]; 0 = never stale
  bool fixed_t0 = false;          ///< use t0_utime instead of the first state's utime
  int64_t t0_utime = 0;
  bool quiet = false;         ///< no stderr lines (the tests)
  double log_interval = 1.0;  ///< at most one stderr line per reason per interval [s]
  /// A command answering a state at t may be applied until t + period + command_grace on the state's
  /// clock (command_t.valid_until_utime): the grace bridges the next command's latency [s].
  double command_grace = 0.02;
  /// The look-ahead on a thread of its own (see the top of this file); else after each command.
  bool planner_thread = false;
  int planner_cpu = -1;  ///< the planner thread's core; -1: any
};

/// Counters a test or the monitor can read.
struct DaemonCounters {
  int states = 0;              ///< states answered by a controller step
  int duplicates = 0;          ///< repeated states answered with the cached command
  int restarts = 0;            ///< state stream restarts detected
  int resumes = 0;             ///< stale episodes ended by a state
  int fail_safe_commands = 0;  ///< watchdog commands for a stream that stopped (state_seq = −1, stale_state)
  int waiting_commands = 0;    ///< watchdog commands before the first state (status waiting: no alarm)
  int stale_obstacle_commands = 0;
  int rejected = 0;
  std::array<int, lcm_io::kNumRejections> rejected_by_reason{};
};

template <class Model, int Capacity = kObstacleCapacity, int N = 5>
class ControllerDaemon {
 public:
  using Ctrl = Controller<Model, Capacity, N>;
  /// Obstacles (of any shape) accepted per message; more than the filter's capacity are passed on,
  /// and the controller filters against the nearest `Capacity` (status too_many_obstacles).
  static constexpr int kObstacleBuffer = 8 * Capacity;

  /// Subscribes on `lcm`. `clock` returns monotonic seconds; `wall_utime` the wall clock in µs.
  ControllerDaemon(lcm::LCM& lcm, const Scenario& scenario, SafetyScheme scheme, DaemonOptions options,
                   std::function<double()> clock, std::function<int64_t()> wall_utime)
      : lcm_(lcm),
        options_(std::move(options)),
        controller_(scenario, scheme),
        clock_(std::move(clock)),
        wall_utime_(std::move(wall_utime)),
        watchdog_(options_.timeout, controller_.period(), clock_()),
        diag_writer_(Ctrl::Filter::kMaxBarriers) {
    // A finite watchdog: an infinite timeout would switch off the one guard against a dead state stream.
    if (!(options_.timeout > 0.0 && std::isfinite(options_.timeout)))
      throw std::invalid_argument("--timeout = " + std::to_string(options_.timeout) + ": expected a finite number > 0");
    if (!(options_.obstacle_timeout >= 0.0))
      throw std::invalid_argument("--obstacle-timeout = " + std::to_string(options_.obstacle_timeout) +
                                  ": expected >= 0");
    discs_.list.resize(kObstacleBuffer);
    shapes_.list.resize(kObstacleBuffer);
    advanced_.resize(2 * kObstacleBuffer);
    buffer_.reserve(1 << 16);
    last_rejection_.reserve(256);
    last_log_.fill(-INFINITY);
    state_sub_ = lcm_.subscribe(options_.state_channel, &ControllerDaemon::on_state, this);
    obstacles_sub_ = lcm_.subscribe(options_.obstacles_channel, &ControllerDaemon::on_obstacles, this);
    shapes_sub_ = lcm_.subscribe(options_.obstacle_shapes_channel, &ControllerDaemon::on_obstacle_shapes, this);
    // Warm the messages' buffers once (strings, vectors), so steady-state encoding reuses them.
    const Command<Model>& c = controller_.fail_safe_command(ControllerStatus::kStaleState);
    lcm_io::write_command(c, 0, -1, -1, 0, command_msg_);
    controller_.reset();
    diag_msg_.scenario = scenario.name;
    diag_msg_.daemon_start_utime = wall_utime_();
    diag_msg_.model = Model::kName;
    diag_msg_.scheme = to_string(scheme);
    if (options_.planner_thread && controller_.deferred_planning()) start_planner();
  }
  ~ControllerDaemon() {
    stop_planner();
    lcm_.unsubscribe(state_sub_);
    lcm_.unsubscribe(obstacles_sub_);
    lcm_.unsubscribe(shapes_sub_);
  }
  ControllerDaemon(const ControllerDaemon&) = delete;
  ControllerDaemon& operator=(const ControllerDaemon&) = delete;

  /// Handles at most one message, waiting at most `max_wait` seconds (less when the watchdog is
  /// due), then sends the watchdog's fail-safe command if it is due. Returns false on an LCM error.
  bool spin_once(double max_wait) {
    const double wait = std::min(max_wait, watchdog_.time_to_next_event(clock_()));
    const int ms = static_cast<int>(std::ceil(std::max(0.0, wait) * 1e3));
    const int r = lcm_.handleTimeout(ms);
    check_watchdog();
    return r >= 0 || errno == EINTR;
  }

  /// Sends the fail-safe command now if the watchdog says it is due: status waiting before the first
  /// state has arrived (a vehicle not yet started is no alarm), stale_state once a stream has stopped.
  void check_watchdog() {
    if (!watchdog_.fail_safe_due(clock_())) return;
    if (!announced_stale_) {
      if (has_state_)
        log_line(kLogStale, "no state on %s for more than %.3f s: sending the fail-safe command every %.3f s",
                 options_.state_channel.c_str(), options_.timeout, controller_.period());
      else
        log_line(kLogStale, "waiting for the first state on %s (status waiting, the fail-safe command every %.3f s)",
                 options_.state_channel.c_str(), controller_.period());
      announced_stale_ = true;
    }
    // Waiting for a vehicle not yet started is no alarm: only a stream that stopped counts.
    ++(has_state_ ? counters_.fail_safe_commands : counters_.waiting_commands);
    const Command<Model>& c =
        controller_.fail_safe_command(has_state_ ? ControllerStatus::kStaleState : ControllerStatus::kWaiting);
    publish(c, false, -1, -1);
  }

  const DaemonCounters& counters() const { return counters_; }
  const Ctrl& controller() const { return controller_; }
  const Watchdog& watchdog() const { return watchdog_; }
  const command_t& last_command() const { return command_msg_; }
  const diagnostics_t& last_diagnostics() const { return diag_msg_; }
  /// The look-ahead runs on its own thread.
  bool planner_threaded() const { return planner_.joinable(); }
  /// Look-ahead answers that examined samples (the planner thread's, or after each command).
  long plans() const { return plans_.load(std::memory_order_relaxed); }

 private:
  enum LogKind {
    kLogReject = 0,
    kLogStale = lcm_io::kNumRejections,
    kLogRestart,
    kLogResume,
    kLogObstacles,
    kNumLogKinds
  };

  /// The latest accepted obstacles of one channel.
  struct ObstacleStream {
    std::vector<Obstacle> list;
    int count = 0;
    int64_t utime = 0;
    bool heard = false;
  };

  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    if (!lcm_io::decode(rbuf->data, static_cast<int>(rbuf->data_size), state_msg_, &detail_))
      return reject(lcm_io::Rejection::kDecode, "state");
    typename Model::State x;
    const lcm_io::Rejection why = lcm_io::read_state<Model>(state_msg_, x, &detail_);
    if (why != lcm_io::Rejection::kNone) return reject(why, "state");
    const int64_t seq = state_msg_.seq, utime = state_msg_.utime;
    const double now = clock_();

    if (has_state_ && seq == last_seq_ && utime == last_utime_) {  // a resend: same answer
      watchdog_.feed(now);
      ++counters_.duplicates;
      publish_cached();
      return;
    }
    if (has_state_ && (seq < last_seq_ || utime < last_utime_)) {
      ++counters_.restarts;
      log_line(kLogRestart,
               "state stream restarted (seq %" PRId64 " -> %" PRId64 ", utime %" PRId64 " -> %" PRId64
               "): controller reset",
               last_seq_, seq, last_utime_, utime);
      controller_.reset();
      if (!options_.fixed_t0) t0_ = utime;
    }
    if (watchdog_.feed(now)) {
      announced_stale_ = false;
      if (has_state_) {  // not the first state after waiting for it
        ++counters_.resumes;
        log_line(kLogResume, "state stream resumed (seq %" PRId64 "): controller reset, normal control", seq);
      }
      controller_.reset();
    }
    if (!has_state_) t0_ = options_.fixed_t0 ? options_.t0_utime : utime;
    has_state_ = true;
    last_seq_ = seq;
    last_utime_ = utime;

    // Obstacles at the state's time: the discs, then the shapes; the age reported is the older
    // stream's (the one the staleness limit bites first).
    double age = -1.0;
    bool heard = false;
    int n = 0;
    for (const ObstacleStream* stream : {&discs_, &shapes_}) {
      if (!stream->heard) continue;
      const double a = static_cast<double>(utime - stream->utime) / 1e6;
      if (!heard || std::abs(a) > std::abs(age)) age = a;
      heard = true;
      for (int j = 0; j < stream->count; ++j) advanced_[n++] = stream->list[j].advanced(a);
    }
    const bool obstacles_stale =
        options_.obstacle_timeout > 0.0 && (!heard || std::abs(age) > options_.obstacle_timeout);
    const double t = static_cast<double>(utime - t0_) / 1e6;  // as mcbf::simulate's clock
    if (obstacles_stale) {
      ++counters_.stale_obstacle_commands;
      if (!heard)
        log_line(kLogObstacles, "no obstacles message on %s or %s yet: answering with the fail-safe command",
                 options_.obstacles_channel.c_str(), options_.obstacle_shapes_channel.c_str());
      else
        log_line(kLogObstacles, "obstacles are %.3f s old (limit %.3f s): answering with the fail-safe command", age,
                 options_.obstacle_timeout);
      const Command<Model>& c = controller_.fail_safe_command(ControllerStatus::kStaleState);
      diag_msg_.num_obstacles = 0;
      diag_msg_.obstacle_age_s = age;
      publish(c, false, seq, utime);
      return;
    }
    const Command<Model>& c = controller_.step(t, x, ObstacleView{advanced_.data(), n});
    ++counters_.states;
    diag_msg_.num_obstacles = n;
    diag_msg_.obstacle_age_s = age;
    publish(c, true, seq, utime);
    // detour.deferred: the look-ahead, after the command is out.
    if (planner_threaded()) sem_post(&wake_);  // lock-free; never blocks
    else if (controller_.plan() > 0) plans_.fetch_add(1, std::memory_order_relaxed);
  }

  void start_planner() {
    if (sem_init(&wake_, 0, 0) != 0) throw std::runtime_error(std::string("sem_init: ") + std::strerror(errno));
    planner_ = std::thread([this] { planner_loop(); });
  }

  void stop_planner() {
    if (!planner_.joinable()) return;
    stop_.store(true, std::memory_order_release);
    sem_post(&wake_);
    planner_.join();
    sem_destroy(&wake_);
  }

  /// The planner thread: below the step (nice 10; SCHED_OTHER whatever the daemon's policy), on
  /// planner_cpu if given; answers the latest request each time it is woken.
  void planner_loop() {
    const sched_param other{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &other);
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
    if (options_.planner_cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(options_.planner_cpu, &set);
      pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    }
    for (;;) {
      while (sem_wait(&wake_) != 0 && errno == EINTR) {
      }
      if (stop_.load(std::memory_order_acquire)) return;
      if (controller_.plan() > 0) plans_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void on_obstacles(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    if (!lcm_io::decode(rbuf->data, static_cast<int>(rbuf->data_size), obstacles_msg_, &detail_))
      return reject(lcm_io::Rejection::kDecode, "obstacles");
    int n = 0;
    const lcm_io::Rejection why =
        lcm_io::read_obstacles(obstacles_msg_, discs_.list.data(), kObstacleBuffer, n, &detail_);
    if (why != lcm_io::Rejection::kNone) return reject(why, "obstacles");
    discs_.count = n;
    discs_.utime = obstacles_msg_.utime;
    discs_.heard = true;
  }

  void on_obstacle_shapes(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    if (!lcm_io::decode(rbuf->data, static_cast<int>(rbuf->data_size), shapes_msg_, &detail_))
      return reject(lcm_io::Rejection::kDecode, "obstacle_shapes");
    int n = 0;
    const lcm_io::Rejection why =
        lcm_io::read_obstacle_shapes(shapes_msg_, shapes_.list.data(), kObstacleBuffer, n, &detail_);
    if (why != lcm_io::Rejection::kNone) return reject(why, "obstacle_shapes");
    shapes_.count = n;
    shapes_.utime = shapes_msg_.utime;
    shapes_.heard = true;
  }

  /// Counts and logs a refused message; detail_ says which field, what value, what was expected.
  /// last_rejection_ keeps its reserved capacity: a flood of bad messages does not allocate.
  void reject(lcm_io::Rejection why, const char* what) {
    ++counters_.rejected;
    ++counters_.rejected_by_reason[static_cast<int>(why)];
    last_rejection_.assign(what).append(": ").append(lcm_io::to_string(why)).append(": ").append(detail_.text);
    log_line(kLogReject + static_cast<int>(why), "rejected a message on the %s channel (%s: %s); %d rejected so far",
             what, lcm_io::to_string(why), detail_.text, counters_.rejected);
  }

  void publish(const Command<Model>& c, bool barriers, int64_t seq, int64_t state_utime) {
    const int64_t now = wall_utime_();
    // An answer is valid one period and the grace from the state it answers. A watchdog command answers
    // no state: lapsed on arrival (0), so that a vehicle braking by its last command's stop goes on
    // with it rather than with an input computed from a state it no longer is in, or from none.
    const int64_t valid_until =
        state_utime >= 0 ? state_utime + std::llround((controller_.period() + options_.command_grace) * 1e6) : 0;
    lcm_io::write_command(c, now, seq, state_utime, valid_until, command_msg_);
    diag_writer_.write(c, controller_.filter(), controller_.filter_result(), barriers, now, seq, state_utime,
                       diag_msg_);
    if (!barriers && seq < 0) {
      diag_msg_.num_obstacles = 0;
      diag_msg_.obstacle_age_s = -1.0;
    }
    diag_msg_.rejected_messages = counters_.rejected;
    diag_msg_.last_rejection = last_rejection_;
    diag_msg_.fail_safe_commands = counters_.fail_safe_commands;
    publish_cached();
  }

  void publish_cached() {
    send(options_.command_channel, command_msg_);
    send(options_.diagnostics_channel, diag_msg_);
  }

  template <class Msg>
  void send(const std::string& channel, const Msg& msg) {
    const int n = msg.getEncodedSize();
    buffer_.resize(static_cast<std::size_t>(n));
    msg.encode(buffer_.data(), 0, n);
    lcm_.publish(channel, buffer_.data(), static_cast<unsigned int>(n));
  }

  void log_line(int kind, const char* fmt, ...) __attribute__((format(printf, 3, 4))) {
    if (options_.quiet) return;
    const double now = clock_();
    if (now - last_log_[kind] < options_.log_interval) return;
    last_log_[kind] = now;
    std::fprintf(stderr, "mcbf-controller: ");
    va_list args;
    va_start(args, fmt);
    std::vfprintf(stderr, fmt, args);
    va_end(args);
    std::fprintf(stderr, "\n");
  }

  lcm::LCM& lcm_;
  DaemonOptions options_;
  Ctrl controller_;
  std::function<double()> clock_;
  std::function<int64_t()> wall_utime_;
  Watchdog watchdog_;
  lcm_io::DiagnosticsWriter diag_writer_;
  lcm::Subscription* state_sub_ = nullptr;
  lcm::Subscription* obstacles_sub_ = nullptr;
  lcm::Subscription* shapes_sub_ = nullptr;

  state_t state_msg_{};
  obstacles_t obstacles_msg_{};
  obstacle_shapes_t shapes_msg_{};
  command_t command_msg_{};
  diagnostics_t diag_msg_{};
  std::vector<uint8_t> buffer_;
  ObstacleStream discs_, shapes_;
  std::vector<Obstacle> advanced_;  // the union at a state's time
  bool has_state_ = false;
  int64_t last_seq_ = 0, last_utime_ = 0, t0_ = 0;
  bool announced_stale_ = false;
  std::string last_rejection_;
  lcm_io::RejectionDetail detail_;
  DaemonCounters counters_{};
  std::array<double, kNumLogKinds> last_log_{};
  std::thread planner_;
  sem_t wake_{};
  std::atomic<bool> stop_{false};
  std::atomic<long> plans_{0};
};

}  // namespace mcbf
