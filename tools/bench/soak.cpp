// The soak benchmark behind `mcbf soak`: a closed loop of 10^6 controller steps (or --steps N)
// with obstacles appearing and disappearing at random, noise on the measured state, non-finite
// states and times, invalid obstacles, more obstacles than the capacity and time jitter — and the
// figures that say whether the control step stays allocation-free, finite, within the input
// bounds and flat in time over the whole run. A benchmark that prints its figures (a table on
// stderr, JSON on stdout or --json FILE), not a CI test; the exit status is non-zero when an
// invariant broke (an allocation, a non-finite command, an input beyond its bounds, an exception,
// a non-finite state not flagged, or a status that did not recover).
//
//   soak [--steps 1000000] [--seed 1] [--model msttr|ssttr] [--scenario turn90,cluttered]
//        [--scenarios DIR] [--windows 10] [--json FILE] [--trace FILE] [--cpu N]
//        [--sigma s1,s2,...] [--noise-scale K] [--p-bad-state P] [--p-bad-time P]
//        [--p-invalid-obstacle P] [--p-overflow P] [--p-jitter P] [--spawn-rate P] [--p-toggle P]
//        [--appear-clearance M]
//
// The loop (everything inside it is allocation-free; the counter runs over all of it):
//  * Plant: the model itself, RK4 at the scenario's simulation.substep with the applied input
//    held over the control period (as mcbf::simulate). The plant state is never noisy.
//  * Episodes: a scenario's run from its initial state (the scenarios named alternate). An episode
//    ends when its time reaches simulation.duration ("completed"), when the vehicle has stood
//    still (|v| < 0.05 m/s) for 5 s before its reference ended ("stalled": random obstacles can
//    block the path), when the tractor is more than 20 m from where its reference is at that time
//    ("diverged": held back by obstacles while the reference went on, or pushed off it) or when the
//    plant's integration fails. Then Controller::reset() (counted, must not allocate either) and
//    the next episode starts at t = 0.
//  * Obstacles handed to step(): the scenario's discs, each switched off and on at random
//    (--p-toggle per step), plus up to 12 random discs (--spawn-rate per step) placed near the
//    path ahead — at the reference 1.5–6 s ahead, up to 6 m either side — with radius 0.3–1.5 m,
//    a third of them moving at 0.2–1.5 m/s in a random direction, alive for 1–10 s. Whatever
//    appears (a new disc, or a scenario disc switching back on) must have a clearance of at least
//    --appear-clearance (default 5 m, more than the largest barrier radius, 3.6 m about the
//    tractor's axle) from both bodies of the true vehicle at that instant; otherwise it is not
//    placed (a scenario disc then waits). This keeps obstacles from appearing on top of the
//    vehicle or inside its safety distance, which no filter can undo; moving discs may still run
//    into it (the vehicle never reverses), and one appearing 5 m ahead at 4 m/s may be too close
//    to brake for: contacts are counted, by the kind of disc, as information. Positions are handed at the true
//    time with their velocities, as the simulator does.
//  * Faults: a burst of 1–3 non-finite measured states (a random component NaN or ±inf;
//    --p-bad-state per step), a NaN time (--p-bad-time), one invalid obstacle appended (NaN or
//    inf coordinate, velocity NaN, radius 0, negative or NaN; --p-invalid-obstacle), an overflow
//    burst of 1–20 steps in which far static discs (40–80 m away) bring the valid obstacles to
//    33–44, more than the capacity 32 (--p-overflow), and time jitter: the step's time off by
//    N(0, 0.15 period), clipped to ±0.5 period (--p-jitter).
//  * Gaussian noise on every measured state (per-component sigma, --sigma, scaled by
//    --noise-scale).
//
// Figures: step time (steady clock around step()) over the run and per window (--windows equal
// windows), a least-squares slope of the per-window median against the step index (the "no
// growth" figure) and the last/first window median ratio, allocations, non-finite command
// fields, input-bound violations, every ControllerStatus's count, the checks of each injected
// fault's status and of recovery, episodes, contacts (true clearance < 0 at a control instant,
// informational), RSS at start and end, context switches.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include "allocation_counter.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/sim/plant.hpp"
#include "percentiles.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kCapacity = mcbf::kObstacleCapacity;
constexpr int kHorizon = 5;
constexpr int kMaxRandom = 12;                               // random discs alive at once
constexpr int kMaxFiller = 44;                               // far discs of an overflow burst
constexpr int kMaxHanded = 8 + kMaxRandom + kMaxFiller + 1;  // + one invalid obstacle
constexpr double kStallSpeed = 0.05, kStallTime = 5.0, kLostDistance = 20.0;

// ------------------------------------------------------------------ options

struct Options {
  long long steps = 1000000;
  unsigned long long seed = 1;
  std::string model = "msttr";
  std::string scenario_names = "turn90,cluttered";
  std::string dir = "scenarios";
  int windows = 10;
  std::string json_out, trace_out;
  int cpu = -1;
  std::vector<double> sigma;  // empty: the model's default
  double noise_scale = 1.0;
  double p_bad_state = 2e-3, p_bad_time = 2e-4, p_invalid_obstacle = 2e-3, p_overflow = 1e-3, p_jitter = 0.05;
  double spawn_rate = 0.1, p_toggle = 0.01;
  double appear_clearance = 5.0;  // [m] from both bodies, for anything that appears
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "soak: %s\n", what.c_str());
  std::exit(2);
}

double parse_double(const char* name, const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v))
    usage_error(std::string(name) + " = '" + s + "': expected a finite number");
  return v;
}

double parse_probability(const char* name, const char* s) {
  const double v = parse_double(name, s);
  if (v < 0.0 || v > 1.0) usage_error(std::string(name) + " = " + s + ": expected a probability in [0, 1]");
  return v;
}

long long parse_count(const char* name, const char* s, long long min) {
  char* end = nullptr;
  const long long v = std::strtoll(s, &end, 10);
  if (end == s || *end != '\0' || v < min)
    usage_error(std::string(name) + " = '" + s + "': expected an integer >= " + std::to_string(min));
  return v;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::size_t end = comma == std::string::npos ? s.size() : comma;
    if (end > start) out.push_back(s.substr(start, end - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fprintf(
          stderr,
          "usage: soak [--steps N] [--seed S] [--model msttr|ssttr] [--scenario A,B] [--scenarios DIR]\n"
          "            [--windows W] [--json FILE] [--trace FILE] [--cpu N] [--sigma s1,...]\n"
          "            [--noise-scale K] [--p-bad-state P] [--p-bad-time P] [--p-invalid-obstacle P]\n"
          "            [--p-overflow P] [--p-jitter P] [--spawn-rate P] [--p-toggle P] [--appear-clearance M]\n"
          "(see the comment at the top of tools/bench/soak.cpp)\n");
      std::exit(0);
    }
    if (i + 1 >= argc) usage_error(a + ": missing value (or unknown flag)");
    const char* v = argv[++i];
    if (a == "--steps") o.steps = parse_count("--steps", v, 1);
    else if (a == "--seed") o.seed = static_cast<unsigned long long>(parse_count("--seed", v, 0));
    else if (a == "--model") o.model = v;
    else if (a == "--scenario") o.scenario_names = v;
    else if (a == "--scenarios") o.dir = v;
    else if (a == "--windows") o.windows = static_cast<int>(parse_count("--windows", v, 1));
    else if (a == "--json") o.json_out = v;
    else if (a == "--trace") o.trace_out = v;
    else if (a == "--cpu") o.cpu = static_cast<int>(parse_count("--cpu", v, 0));
    else if (a == "--sigma") {
      o.sigma.clear();
      for (const std::string& s : split(v)) {
        o.sigma.push_back(parse_double("--sigma", s.c_str()));
        if (o.sigma.back() < 0.0) usage_error("--sigma: " + s + ": a standard deviation must be >= 0");
      }
    } else if (a == "--noise-scale") {
      o.noise_scale = parse_double("--noise-scale", v);
      if (o.noise_scale < 0.0) usage_error("--noise-scale must be >= 0");
    } else if (a == "--p-bad-state") o.p_bad_state = parse_probability("--p-bad-state", v);
    else if (a == "--p-bad-time") o.p_bad_time = parse_probability("--p-bad-time", v);
    else if (a == "--p-invalid-obstacle") o.p_invalid_obstacle = parse_probability("--p-invalid-obstacle", v);
    else if (a == "--p-overflow") o.p_overflow = parse_probability("--p-overflow", v);
    else if (a == "--p-jitter") o.p_jitter = parse_probability("--p-jitter", v);
    else if (a == "--spawn-rate") o.spawn_rate = parse_probability("--spawn-rate", v);
    else if (a == "--p-toggle") o.p_toggle = parse_probability("--p-toggle", v);
    else if (a == "--appear-clearance") o.appear_clearance = parse_double("--appear-clearance", v);
    else usage_error("unknown flag " + a);
  }
  if (o.model != "msttr" && o.model != "ssttr") usage_error("--model = " + o.model + ": expected msttr or ssttr");
  if (o.windows > o.steps) o.windows = static_cast<int>(o.steps);
  return o;
}

// ------------------------------------------------------------------ statistics

using mcbf::bench::json;
using mcbf::bench::Percentiles;
using mcbf::bench::percentiles;

/// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2) return 0.0;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < n; ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  return sxx > 0 ? sxy / sxx : 0.0;
}

long rss_now_kb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long pages = 0, resident = 0;
  const int got = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return got == 2 ? resident * (sysconf(_SC_PAGESIZE) / 1024) : -1;
}

long rss_max_kb() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_maxrss;
}

// ------------------------------------------------------------------ the loop

/// Bits of one step's trace row: what was injected.
enum Injected : unsigned {
  kBadState = 1u,       // a non-finite component in the measured state
  kBadTime = 2u,        // t = NaN
  kBadObstacle = 4u,    // one invalid obstacle appended
  kOverflow = 8u,       // more valid obstacles than the capacity
  kJitter = 16u,        // the time was jittered
  kEpisodeStart = 32u,  // first step of an episode (after reset())
};

struct TraceRow {
  int episode;
  float t;
  float step_us;
  unsigned char status;
  unsigned char injected;
  unsigned char handed;        // obstacles handed to step()
  unsigned char valid;         // of which valid
  float clearance;             // true clearance to the nearest valid obstacle at this instant [m]
  unsigned char nearest_kind;  // 0 scenario, 1 random static, 2 random moving
};

struct RandomDisc {
  bool alive = false;
  bool moving = false;
  mcbf::Obstacle o;  // at spawn time
  double t_spawn = 0.0, t_death = 0.0;
};

/// One scenario's closed loop: its controller, its plant on the simulator's clock, its obstacles.
template <class Model>
struct Track {
  mcbf::Scenario scenario;
  mcbf::Controller<Model, kCapacity, kHorizon> controller;
  mcbf::PlantClock clock;
  typename Model::State x0;
  mcbf::Plant<Model> plant;
  explicit Track(const mcbf::Scenario& s)
      : scenario(s),
        controller(s, s.safety.scheme),
        clock(s, controller.period()),
        x0(controller.initial_state()),
        plant(controller.model(), x0, clock.substep()) {
    if (s.obstacles.size() > 8) throw std::invalid_argument(s.source + ": the soak takes at most 8 scenario obstacles");
  }
};

struct Results {
  long long steps = 0;
  std::size_t allocations_loop = 0, allocations_in_step = 0, allocations_in_reset = 0;
  long long non_finite = 0, bound_violations = 0, bound_excess_any = 0;
  double max_bound_excess = 0.0;
  long long status_counts[mcbf::kNumControllerStatuses] = {};
  long long first_step_by_status[mcbf::kNumControllerStatuses];  // -1: never (set in the constructor)
  Results() { std::fill(std::begin(first_step_by_status), std::end(first_step_by_status), -1LL); }
  long long guard_fail_safes = 0, first_guard_fail_safe_step = -1;
  long long episodes = 0, completed = 0, stalled = 0, diverged = 0, plant_failures = 0;
  long long inj_bad_state = 0, inj_bad_time = 0, inj_bad_obstacle = 0, inj_overflow = 0, inj_jitter = 0;
  long long spawned = 0, spawned_moving = 0, spawn_rejected = 0, toggles_off = 0, toggles_on = 0, toggle_waits = 0;
  long long bad_state_not_flagged = 0, good_state_flagged_invalid = 0, recovery_steps_checked = 0,
            recovery_failures = 0;
  long long bad_obstacle_not_flagged = 0, overflow_not_flagged = 0;
  long long first_recovery_failure_step = -1, first_missed_flag_step = -1, first_non_finite_step = -1,
            first_bound_violation_step = -1, first_allocation_step = -1;
  int first_bound_violation_component = -1, first_bound_violation_status = -1;
  double first_bound_violation_value = 0.0;
  long long contact_steps = 0, contact_static = 0, contact_moving = 0, contact_scenario = 0, episodes_with_contact = 0;
  double min_clearance = INFINITY;
  long long handed_max = 0, valid_max = 0;
  double handed_sum = 0.0;
  long long steps_over_1ms = 0;
  long invol_cs = 0, vol_cs = 0;
  long rss_max_start = 0, rss_max_end = 0, rss_now_start = 0, rss_now_end = 0;
  double wall_s = 0.0, simulated_s = 0.0;
  std::string exception;
  long long exception_step = -1;
  std::vector<double> step_us;
  std::vector<Percentiles> window_stats;
  std::vector<long long> window_first;
  std::vector<long> window_invol;
  std::vector<long> window_rss;  // resident set [kB] at the end of each window
};

template <class Model>
typename Model::State default_sigma() {
  typename Model::State s;
  if constexpr (Model::kNx == 8) {
    s << 0.02, 0.02, 0.02, 0.05, 0.002, 0.002, 0.002, 0.002;  // x1 y1 [m], v [m/s], a [m/s²], θ ψ δ1 δ2 [rad]
  } else {
    s << 0.02, 0.02, 0.02, 0.002, 0.002;  // x1 y1 [m], v [m/s], θ ψ [rad]
  }
  return s;
}

template <class Model>
Results soak(const Options& opt, std::vector<std::unique_ptr<Track<Model>>>& tracks, std::vector<TraceRow>& trace) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  Results R;
  R.step_us.assign(opt.steps, 0.0);
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * U(rng); };
  auto chance = [&](double p) { return p > 0.0 && U(rng) < p; };

  State sigma = default_sigma<Model>();
  if (!opt.sigma.empty()) {
    if (static_cast<int>(opt.sigma.size()) != Model::kNx)
      usage_error("--sigma: " + std::to_string(opt.sigma.size()) + " values, the " + Model::kName + " has " +
                  std::to_string(Model::kNx) + " state components");
    for (int i = 0; i < Model::kNx; ++i) sigma[i] = opt.sigma[i];
  }
  sigma *= opt.noise_scale;

  // Everything the loop touches, allocated before it.
  std::array<mcbf::Obstacle, kMaxHanded> handed{};
  std::array<unsigned char, kMaxHanded> kind{};  // 0 scenario, 1 random static, 2 random moving, 3 filler, 4 invalid
  std::array<RandomDisc, kMaxRandom> discs{};
  std::array<mcbf::Obstacle, kMaxFiller> fillers{};
  std::array<bool, 8> present{};
  int filler_count = 0, overflow_left = 0, bad_state_left = 0;

  int track_index = 0;
  Track<Model>* tr = tracks[0].get();
  State x = tr->x0;
  long long k_episode = 0;  // control steps into the episode
  double still_since = -1.0;
  bool contact_this_episode = false;
  bool prev_invalid_state = false;
  const bool want_trace = !trace.empty();

  auto start_episode = [&](bool first) {
    if (!first) {
      track_index = (track_index + 1) % static_cast<int>(tracks.size());
      tr = tracks[track_index].get();
    }
    const std::size_t a0 = mcbf::test::detail::g_allocations.load();
    tr->controller.reset();
    R.allocations_in_reset += mcbf::test::detail::g_allocations.load() - a0;
    tr->plant.reset(tr->x0);
    x = tr->x0;
    k_episode = 0;
    still_since = -1.0;
    contact_this_episode = false;
    for (auto& d : discs) d.alive = false;
    for (auto& p : present) p = true;
    overflow_left = 0;
    ++R.episodes;
  };

  // Can an obstacle appear here now? (clearance >= --appear-clearance from both true bodies)
  auto may_appear = [&](const mcbf::Obstacle& o) {
    const auto& model = tr->controller.model();
    return mcbf::clearance(model, x, mcbf::Body::kTractor, o) >= opt.appear_clearance &&
           mcbf::clearance(model, x, mcbf::Body::kTrailer, o) >= opt.appear_clearance;
  };

  start_episode(true);
  rusage ru0{}, ru1{};
  R.rss_max_start = rss_max_kb();
  R.rss_now_start = rss_now_kb();
  const auto wall0 = Clock::now();
  getrusage(RUSAGE_THREAD, &ru0);

  const long long per_window = (opt.steps + opt.windows - 1) / opt.windows;
  long long i = 0;
  try {
    for (int w = 0; w < opt.windows && i < opt.steps; ++w) {
      const long long w_end = std::min(opt.steps, i + per_window);
      R.window_first.push_back(i);
      rusage wr0{}, wr1{};
      getrusage(RUSAGE_THREAD, &wr0);
      {
        mcbf::test::AllocationCounter counter;  // on for the whole window's loop, harness included
        for (; i < w_end; ++i) {
          auto& ctrl = tr->controller;
          const auto& model = ctrl.model();
          const auto& ref = ctrl.reference();
          const double period = ctrl.period();
          const double t = static_cast<double>(k_episode) * period;  // the true time of this control instant
          unsigned injected = k_episode == 0 ? kEpisodeStart : 0u;

          // ---- obstacles: scenario discs toggling, random discs living and dying, faults
          const auto& sobs = tr->scenario.obstacles;
          const int ns = static_cast<int>(sobs.size());
          for (int j = 0; j < ns; ++j) {
            if (present[j]) {
              if (chance(opt.p_toggle)) {
                present[j] = false;
                ++R.toggles_off;
              }
            } else if (chance(std::min(1.0, 10.0 * opt.p_toggle))) {  // off for ~1/10 of the time it is on
              if (may_appear(sobs[j].advanced(t))) {
                present[j] = true;
                ++R.toggles_on;
              } else {
                ++R.toggle_waits;
              }
            }
          }
          for (auto& d : discs)
            if (d.alive && t >= d.t_death) d.alive = false;
          if (chance(opt.spawn_rate)) {
            RandomDisc* slot = nullptr;
            for (auto& d : discs)
              if (!d.alive) {
                slot = &d;
                break;
              }
            if (slot) {
              const double ta = std::min(t + uniform(1.5, 6.0), ref.duration());
              const State xr = ref.state(ta);
              const double th = xr[Model::kTheta], lat = uniform(-6.0, 6.0), lon = uniform(-2.0, 2.0);
              mcbf::Obstacle o;
              o.x = xr[Model::kX1] + lon * std::cos(th) - lat * std::sin(th);
              o.y = xr[Model::kY1] + lon * std::sin(th) + lat * std::cos(th);
              o.radius = uniform(0.3, 1.5);
              const bool moving = U(rng) < 1.0 / 3.0;
              if (moving) {
                const double sp = uniform(0.2, 1.5), dir = uniform(-M_PI, M_PI);
                o.vx = sp * std::cos(dir);
                o.vy = sp * std::sin(dir);
              }
              if (may_appear(o)) {
                slot->alive = true;
                slot->moving = moving;
                slot->o = o;
                slot->t_spawn = t;
                slot->t_death = t + uniform(1.0, 10.0);
                ++R.spawned;
                R.spawned_moving += moving;
              } else {
                ++R.spawn_rejected;
              }
            }
          }
          int n = 0;
          for (int j = 0; j < ns; ++j)
            if (present[j]) {
              kind[n] = 0;
              handed[n++] = sobs[j].advanced(t);
            }
          for (const auto& d : discs)
            if (d.alive) {
              kind[n] = d.moving ? 2 : 1;
              handed[n++] = d.o.advanced(t - d.t_spawn);
            }
          if (overflow_left == 0 && chance(opt.p_overflow)) {
            overflow_left = 1 + static_cast<int>(U(rng) * 20.0);
            const int target = 33 + static_cast<int>(U(rng) * 12.0);  // valid obstacles 33..44
            filler_count = std::min(kMaxFiller, std::max(0, target - n));
            for (int j = 0; j < filler_count; ++j) {
              const double r = uniform(40.0, 80.0), a = uniform(-M_PI, M_PI);
              fillers[j] =
                  mcbf::Obstacle{x[Model::kX1] + r * std::cos(a), x[Model::kY1] + r * std::sin(a), 1.0, 0.0, 0.0};
            }
          }
          if (overflow_left > 0) {
            for (int j = 0; j < filler_count; ++j) {
              kind[n] = 3;
              handed[n++] = fillers[j];
            }
            --overflow_left;
          }
          const int valid = n;
          if (valid > kCapacity) {
            injected |= kOverflow;
            ++R.inj_overflow;
          }
          if (chance(opt.p_invalid_obstacle)) {
            mcbf::Obstacle o = n > 0 ? handed[0] : mcbf::Obstacle{x[Model::kX1] + 10.0, x[Model::kY1], 1.0, 0.0, 0.0};
            switch (static_cast<int>(U(rng) * 6.0)) {
              case 0: o.x = NAN; break;
              case 1: o.y = INFINITY; break;
              case 2: o.radius = 0.0; break;
              case 3: o.radius = -uniform(0.1, 2.0); break;
              case 4: o.radius = NAN; break;
              default: o.vx = NAN; break;
            }
            const int at = static_cast<int>(U(rng) * (n + 1));  // anywhere in the list
            handed[n] = handed[at];
            kind[n] = kind[at];
            handed[at] = o;
            kind[at] = 4;
            ++n;
            injected |= kBadObstacle;
            ++R.inj_bad_obstacle;
          }
          R.handed_max = std::max<long long>(R.handed_max, n);
          R.valid_max = std::max<long long>(R.valid_max, valid);
          R.handed_sum += n;

          // ---- the measured state and time
          State xm = x;
          for (int c = 0; c < Model::kNx; ++c) xm[c] += sigma[c] * N01(rng);
          if (bad_state_left == 0 && chance(opt.p_bad_state)) {
            const double u = U(rng);
            bad_state_left = u < 0.7 ? 1 : u < 0.9 ? 2 : 3;
          }
          if (bad_state_left > 0) {
            const int c = static_cast<int>(U(rng) * Model::kNx);
            const double u = U(rng);
            xm[c] = u < 0.5 ? NAN : u < 0.75 ? INFINITY : -INFINITY;
            --bad_state_left;
            injected |= kBadState;
            ++R.inj_bad_state;
          }
          double tm = t;
          if (chance(opt.p_jitter)) {
            tm += std::clamp(0.15 * period * N01(rng), -0.5 * period, 0.5 * period);
            injected |= kJitter;
            ++R.inj_jitter;
          }
          if (chance(opt.p_bad_time)) {
            tm = NAN;
            injected |= kBadTime;
            ++R.inj_bad_time;
          }

          // ---- the step, timed
          const mcbf::ObstacleView view{handed.data(), n};
          const std::size_t a0 = mcbf::test::detail::g_allocations.load(std::memory_order_relaxed);
          const auto t0 = Clock::now();
          const mcbf::Command<Model>& cmd = ctrl.step(tm, xm, view);
          const auto t1 = Clock::now();
          ctrl.plan();  // detour.deferred: the look-ahead after the command (not timed as the step)
          const std::size_t da = mcbf::test::detail::g_allocations.load(std::memory_order_relaxed) - a0;
          const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
          R.step_us[i] = us;
          R.steps_over_1ms += us > 1000.0;
          if (da > 0) {
            R.allocations_in_step += da;
            if (R.first_allocation_step < 0) R.first_allocation_step = i;
          }

          // ---- the command's invariants
          const int st = static_cast<int>(cmd.status);
          if (st >= 0 && st < mcbf::kNumControllerStatuses) {
            ++R.status_counts[st];
            if (R.first_step_by_status[st] < 0) R.first_step_by_status[st] = i;
          }
          // A fail-safe for a filter failure although the safety QP itself answered (ok or relaxed):
          // the controller's final guard replaced the filter's answer.
          if (cmd.status == mcbf::ControllerStatus::kFilterFailure && cmd.filtered &&
              cmd.filter_status != mcbf::SafetyStatus::kQpFailure &&
              cmd.filter_status != mcbf::SafetyStatus::kInvalidState) {
            ++R.guard_fail_safes;
            if (R.first_guard_fail_safe_step < 0) R.first_guard_fail_safe_step = i;
          }
          if (!cmd.u_safe.allFinite() || !cmd.u_nom.allFinite()) {
            ++R.non_finite;
            if (R.first_non_finite_step < 0) R.first_non_finite_step = i;
          }
          const Input umax = model.input_max();
          for (int c = 0; c < Model::kNu; ++c) {
            // Beyond the bound by more than 1e-9 (relative for bounds above 1: the QP's own
            // tolerance, and the controller's final guard). Any excess at all is kept apart.
            const double excess = std::abs(cmd.u_safe[c]) - umax[c];
            if (excess > 0.0) {
              ++R.bound_excess_any;
              if (excess > R.max_bound_excess) R.max_bound_excess = excess;
            }
            if (excess > 1e-9 * std::max(1.0, umax[c]) || std::isnan(excess)) {
              ++R.bound_violations;
              if (R.first_bound_violation_step < 0) {
                R.first_bound_violation_step = i;
                R.first_bound_violation_component = c;
                R.first_bound_violation_value = cmd.u_safe[c];
                R.first_bound_violation_status = st;
              }
            }
          }
          const bool input_bad = (injected & (kBadState | kBadTime)) != 0;
          const bool is_invalid_state = cmd.status == mcbf::ControllerStatus::kInvalidState;
          if (input_bad && !is_invalid_state) {
            ++R.bad_state_not_flagged;
            if (R.first_missed_flag_step < 0) R.first_missed_flag_step = i;
          }
          if (!input_bad && is_invalid_state) {
            ++R.good_state_flagged_invalid;
            if (prev_invalid_state && R.first_recovery_failure_step < 0) R.first_recovery_failure_step = i;
          }
          if (prev_invalid_state && !input_bad) {
            ++R.recovery_steps_checked;
            if (is_invalid_state) ++R.recovery_failures;
          }
          prev_invalid_state = is_invalid_state;
          // By severity, not by code (codes are wire values: "blocked" came last but ranks low).
          const int rank = mcbf::severity(cmd.status);
          if (!input_bad && (injected & kBadObstacle) &&
              rank < mcbf::severity(mcbf::ControllerStatus::kInvalidObstacle))
            ++R.bad_obstacle_not_flagged;
          if (!input_bad && (injected & kOverflow) && rank < mcbf::severity(mcbf::ControllerStatus::kTooManyObstacles))
            ++R.overflow_not_flagged;

          // ---- contact at this control instant (the true state and the valid obstacles), informational
          double dmin = INFINITY;
          int kmin = -1;
          for (int j = 0; j < n; ++j) {
            if (kind[j] == 4 || kind[j] == 3) continue;  // invalid, or a far filler
            for (mcbf::Body b : {mcbf::Body::kTractor, mcbf::Body::kTrailer}) {
              const double d = mcbf::clearance(model, x, b, handed[j]);
              if (d < dmin) dmin = d, kmin = j;
            }
          }
          if (dmin < R.min_clearance) R.min_clearance = dmin;
          if (dmin < 0.0) {
            ++R.contact_steps;
            if (kind[kmin] == 0) ++R.contact_scenario;
            else if (kind[kmin] == 1) ++R.contact_static;
            else ++R.contact_moving;
            if (!contact_this_episode) ++R.episodes_with_contact;
            contact_this_episode = true;
          }

          if (want_trace)
            trace[i] = TraceRow{static_cast<int>(R.episodes - 1),
                                static_cast<float>(t),
                                static_cast<float>(us),
                                static_cast<unsigned char>(st),
                                static_cast<unsigned char>(injected),
                                static_cast<unsigned char>(n),
                                static_cast<unsigned char>(valid),
                                static_cast<float>(dmin),
                                static_cast<unsigned char>(kmin >= 0 ? kind[kmin] : 255)};

          // ---- the plant: RK4 at the substep with the applied input held
          bool plant_ok = true;
          tr->plant.apply(cmd.u_safe);
          for (int s = 0; s < tr->clock.samples_per_control() && plant_ok; ++s) plant_ok = tr->plant.advance();
          x = tr->plant.state();
          ++k_episode;
          R.simulated_s += period;
          const double t_next = static_cast<double>(k_episode) * period;

          // ---- end of the episode?
          bool end = false;
          if (!plant_ok) {
            ++R.plant_failures;
            end = true;
          } else if (t_next >= tr->scenario.simulation.duration - 1e-9) {
            ++R.completed;
            end = true;
          } else {
            if (std::abs(x[Model::kV]) < kStallSpeed && t_next < ref.duration()) {
              if (still_since < 0) still_since = t_next;
              if (t_next - still_since >= kStallTime) {
                ++R.stalled;
                end = true;
              }
            } else {
              still_since = -1.0;
            }
            const State xr = ref.state(t_next);
            if (!end && std::hypot(x[Model::kX1] - xr[Model::kX1], x[Model::kY1] - xr[Model::kY1]) > kLostDistance) {
              ++R.diverged;
              end = true;
            }
          }
          if (end) start_episode(false);
        }
        R.allocations_loop += counter.count();
      }
      getrusage(RUSAGE_THREAD, &wr1);
      R.window_invol.push_back(wr1.ru_nivcsw - wr0.ru_nivcsw);
      R.window_rss.push_back(rss_now_kb());  // before this window's statistics allocate anything
      const std::vector<double> wv(R.step_us.begin() + R.window_first.back(), R.step_us.begin() + i);
      R.window_stats.push_back(percentiles(wv));
      const Percentiles& p = R.window_stats.back();
      std::fprintf(
          stderr,
          "soak: window %2d/%d  steps %8lld..%8lld  p50 %7.2f  p99 %7.2f  p99.9 %8.2f  max %9.2f us  preempted %ld\n",
          w + 1, opt.windows, R.window_first.back(), i - 1, p.p50, p.p99, p.p999, p.max, R.window_invol.back());
    }
  } catch (const std::exception& e) {
    R.exception = e.what();
    R.exception_step = i;
  } catch (...) {
    R.exception = "unknown exception";
    R.exception_step = i;
  }
  getrusage(RUSAGE_THREAD, &ru1);
  R.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  R.steps = i;
  R.step_us.resize(i);
  R.invol_cs = ru1.ru_nivcsw - ru0.ru_nivcsw;
  R.vol_cs = ru1.ru_nvcsw - ru0.ru_nvcsw;
  R.rss_max_end = rss_max_kb();
  R.rss_now_end = rss_now_kb();
  return R;
}

// ------------------------------------------------------------------ report

std::string load_average() {
  double l[3] = {-1, -1, -1};
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &l[0], &l[1], &l[2]) != 3) l[0] = l[1] = l[2] = -1;
    std::fclose(f);
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f]", l[0], l[1], l[2]);
  return buf;
}

int report(const Options& opt, const Results& R, const std::vector<std::string>& names, const std::string& load_before,
           double period, const std::vector<TraceRow>& trace) {
  const Percentiles all = percentiles(R.step_us);
  std::vector<double> kept;
  kept.reserve(R.step_us.size());
  for (double d : R.step_us)
    if (d <= 1000.0) kept.push_back(d);
  const Percentiles below = percentiles(kept);
  std::vector<double> centre, med, p99;
  for (std::size_t w = 0; w < R.window_stats.size(); ++w) {
    centre.push_back(R.window_first[w] + 0.5 * R.window_stats[w].n);
    med.push_back(R.window_stats[w].p50);
    p99.push_back(R.window_stats[w].p99);
  }
  const double slope_ns = slope(centre, med) * 1e3 * 1e5;  // µs/step → ns per 10^5 steps
  const double slope99_ns = slope(centre, p99) * 1e3 * 1e5;
  const double ratio = med.size() >= 2 && med.front() > 0 ? med.back() / med.front() : 1.0;
  const double mmin = med.empty() ? 0 : *std::min_element(med.begin(), med.end());
  const double mmax = med.empty() ? 0 : *std::max_element(med.begin(), med.end());

  const bool complete = R.steps == opt.steps && R.exception.empty();
  const bool ok = complete && R.allocations_loop == 0 && R.allocations_in_step == 0 && R.allocations_in_reset == 0 &&
                  R.non_finite == 0 && R.bound_violations == 0 && R.bad_state_not_flagged == 0 &&
                  R.good_state_flagged_invalid == 0 && R.recovery_failures == 0 && R.bad_obstacle_not_flagged == 0 &&
                  R.overflow_not_flagged == 0;

  std::string j = "{\n\"tool\": \"soak\", \"model\": \"" + opt.model + "\", \"scenarios\": [";
  for (std::size_t k = 0; k < names.size(); ++k) j += (k ? ", \"" : "\"") + names[k] + "\"";
  char buf[4096];
  std::snprintf(buf, sizeof buf,
                "], \"seed\": %llu, \"steps_requested\": %lld, \"steps\": %lld, \"control_period_s\": %.6g,\n"
                "\"simulated_s\": %.1f, \"wall_s\": %.3f, \"load_average_before\": %s, \"load_average_after\": %s,\n"
                "\"ok\": %s, \"exception\": %s, \"exception_step\": %lld,\n",
                opt.seed, opt.steps, R.steps, period, R.simulated_s, R.wall_s, load_before.c_str(),
                load_average().c_str(), ok ? "true" : "false",
                R.exception.empty() ? "null" : ("\"" + R.exception + "\"").c_str(), R.exception_step);
  j += buf;
  j += "\"step_us\": " + json(all) + ",\n\"step_us_below_1ms\": " + json(below) + ",\n";
  std::snprintf(
      buf, sizeof buf,
      "\"steps_over_1ms\": %lld, \"involuntary_context_switches\": %ld, \"voluntary_context_switches\": %ld,\n"
      "\"growth\": {\"median_slope_ns_per_1e5_steps\": %.3f, \"p99_slope_ns_per_1e5_steps\": %.3f, "
      "\"last_over_first_median\": %.4f, \"window_median_min_us\": %.4f, \"window_median_max_us\": %.4f},\n",
      R.steps_over_1ms, R.invol_cs, R.vol_cs, slope_ns, slope99_ns, ratio, mmin, mmax);
  j += buf;
  j += "\"windows\": [";
  for (std::size_t w = 0; w < R.window_stats.size(); ++w) {
    std::snprintf(buf, sizeof buf,
                  "%s\n  {\"first_step\": %lld, \"involuntary_context_switches\": %ld, \"rss_kb\": %ld, \"us\": %s}",
                  w ? "," : "", R.window_first[w], R.window_invol[w], R.window_rss[w], json(R.window_stats[w]).c_str());
    j += buf;
  }
  j += "],\n";
  std::snprintf(buf, sizeof buf,
                "\"allocations\": %zu, \"allocations_in_step\": %zu, \"allocations_in_reset\": %zu, "
                "\"first_allocation_step\": %lld,\n"
                "\"non_finite_commands\": %lld, \"first_non_finite_step\": %lld,\n"
                "\"bound_violations\": %lld, \"bound_excess_any\": %lld, \"max_bound_excess\": %.3g, "
                "\"first_bound_violation\": {\"step\": %lld, "
                "\"component\": %d, \"u_safe\": %.17g, \"status\": \"%s\"},\n",
                R.allocations_loop, R.allocations_in_step, R.allocations_in_reset, R.first_allocation_step,
                R.non_finite, R.first_non_finite_step, R.bound_violations, R.bound_excess_any, R.max_bound_excess,
                R.first_bound_violation_step, R.first_bound_violation_component, R.first_bound_violation_value,
                R.first_bound_violation_status < 0
                    ? "none"
                    : mcbf::to_string(static_cast<mcbf::ControllerStatus>(R.first_bound_violation_status)));
  j += buf;
  j += "\"status_counts\": {";
  for (int s = 0; s < mcbf::kNumControllerStatuses; ++s)
    j += std::string(s ? ", \"" : "\"") + mcbf::to_string(static_cast<mcbf::ControllerStatus>(s)) +
         "\": " + std::to_string(R.status_counts[s]);
  j += "},\n\"first_step_by_status\": {";
  for (int s = 0; s < mcbf::kNumControllerStatuses; ++s)
    j += std::string(s ? ", \"" : "\"") + mcbf::to_string(static_cast<mcbf::ControllerStatus>(s)) +
         "\": " + std::to_string(R.first_step_by_status[s]);
  std::snprintf(buf, sizeof buf,
                "},\n\"fail_safes_by_final_guard\": %lld, \"first_fail_safe_by_final_guard_step\": %lld,\n",
                R.guard_fail_safes, R.first_guard_fail_safe_step);
  j += buf;
  std::snprintf(
      buf, sizeof buf,
      "\"checks\": {\"bad_state_not_flagged\": %lld, \"first_missed_flag_step\": %lld, "
      "\"good_state_flagged_invalid\": %lld, \"recovery_steps_checked\": %lld, \"recovery_failures\": %lld, "
      "\"first_recovery_failure_step\": %lld, \"bad_obstacle_not_flagged\": %lld, \"overflow_not_flagged\": %lld},\n"
      "\"injected\": {\"bad_state_steps\": %lld, \"bad_time_steps\": %lld, \"invalid_obstacle_steps\": %lld, "
      "\"overflow_steps\": %lld, \"jittered_steps\": %lld, \"random_discs_spawned\": %lld, \"moving_spawned\": %lld, "
      "\"spawns_rejected_too_close\": %lld, \"scenario_discs_off\": %lld, \"scenario_discs_on\": %lld, "
      "\"scenario_discs_kept_off_too_close\": %lld},\n"
      "\"obstacles_handed\": {\"max\": %lld, \"max_valid\": %lld, \"mean\": %.3f},\n"
      "\"episodes\": {\"started\": %lld, \"completed\": %lld, \"stalled\": %lld, \"diverged\": %lld, "
      "\"plant_failures\": %lld},\n"
      "\"contacts\": {\"steps\": %lld, \"episodes\": %lld, \"with_scenario_disc\": %lld, \"with_static_random\": %lld, "
      "\"with_moving_random\": %lld, \"min_clearance_m\": %.4f},\n"
      "\"rss_kb\": {\"max_start\": %ld, \"max_end\": %ld, \"now_start\": %ld, \"now_end\": %ld, "
      "\"after_first_window\": %ld, \"after_last_window\": %ld},\n",
      R.bad_state_not_flagged, R.first_missed_flag_step, R.good_state_flagged_invalid, R.recovery_steps_checked,
      R.recovery_failures, R.first_recovery_failure_step, R.bad_obstacle_not_flagged, R.overflow_not_flagged,
      R.inj_bad_state, R.inj_bad_time, R.inj_bad_obstacle, R.inj_overflow, R.inj_jitter, R.spawned, R.spawned_moving,
      R.spawn_rejected, R.toggles_off, R.toggles_on, R.toggle_waits, R.handed_max, R.valid_max,
      R.steps ? R.handed_sum / R.steps : 0.0, R.episodes, R.completed, R.stalled, R.diverged, R.plant_failures,
      R.contact_steps, R.episodes_with_contact, R.contact_scenario, R.contact_static, R.contact_moving,
      std::isfinite(R.min_clearance) ? R.min_clearance : -1.0, R.rss_max_start, R.rss_max_end, R.rss_now_start,
      R.rss_now_end, R.window_rss.empty() ? -1L : R.window_rss.front(),
      R.window_rss.empty() ? -1L : R.window_rss.back());
  j += buf;
  std::snprintf(
      buf, sizeof buf,
      "\"options\": {\"p_bad_state\": %g, \"p_bad_time\": %g, \"p_invalid_obstacle\": %g, \"p_overflow\": %g, "
      "\"p_jitter\": %g, \"spawn_rate\": %g, \"p_toggle\": %g, \"appear_clearance_m\": %g, \"noise_scale\": %g, "
      "\"windows\": %d, \"cpu\": %d}\n}\n",
      opt.p_bad_state, opt.p_bad_time, opt.p_invalid_obstacle, opt.p_overflow, opt.p_jitter, opt.spawn_rate,
      opt.p_toggle, opt.appear_clearance, opt.noise_scale, opt.windows, opt.cpu);
  j += buf;

  std::FILE* out = opt.json_out.empty() ? stdout : std::fopen(opt.json_out.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "soak: cannot write %s\n", opt.json_out.c_str());
    return 2;
  }
  std::fputs(j.c_str(), out);
  if (out != stdout) std::fclose(out);

  if (!opt.trace_out.empty()) {
    std::FILE* f = std::fopen(opt.trace_out.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "soak: cannot write %s\n", opt.trace_out.c_str());
      return 2;
    }
    std::fprintf(f, "step,episode,t,status,injected,handed,valid,step_us,clearance,nearest_kind\n");
    for (long long k = 0; k < R.steps; ++k) {
      const TraceRow& r = trace[k];
      std::fprintf(f, "%lld,%d,%.3f,%d,%d,%d,%d,%.3f,%.4f,%d\n", k, r.episode, r.t, r.status, r.injected, r.handed,
                   r.valid, r.step_us, r.clearance, r.nearest_kind);
    }
    std::fclose(f);
  }

  // The human-readable table.
  std::fprintf(
      stderr, "\nsoak — %s, %s, seed %llu: %lld of %lld steps (%.0f s simulated, %.1f s wall), %lld episodes\n",
      opt.model.c_str(), opt.scenario_names.c_str(), opt.seed, R.steps, opt.steps, R.simulated_s, R.wall_s, R.episodes);
  std::fprintf(stderr, "load average before %s, after %s; involuntary context switches %ld, steps > 1 ms %lld\n",
               load_before.c_str(), load_average().c_str(), R.invol_cs, R.steps_over_1ms);
  std::fprintf(stderr, "step (us)         p50 %7.2f  p99 %7.2f  p99.9 %8.2f  max %9.2f  mean %7.2f\n", all.p50, all.p99,
               all.p999, all.max, all.mean);
  std::fprintf(stderr, "steps <= 1 ms     p50 %7.2f  p99 %7.2f  p99.9 %8.2f  max %9.2f\n", below.p50, below.p99,
               below.p999, below.max);
  std::fprintf(stderr,
               "growth            window median slope %+.2f ns per 1e5 steps (p99 %+.2f), last/first %.4f, range "
               "%.2f..%.2f us\n",
               slope_ns, slope99_ns, ratio, mmin, mmax);
  std::fprintf(stderr, "allocations       %zu (in step %zu, in reset %zu)\n", R.allocations_loop, R.allocations_in_step,
               R.allocations_in_reset);
  std::fprintf(stderr,
               "non-finite        %lld commands;  input bound violations %lld (beyond 1e-9 rel.; any excess at all: "
               "%lld, max %.3g)\n",
               R.non_finite, R.bound_violations, R.bound_excess_any, R.max_bound_excess);
  std::fprintf(stderr, "statuses         ");
  for (int s = 0; s < mcbf::kNumControllerStatuses; ++s)
    std::fprintf(stderr, " %s %lld", mcbf::to_string(static_cast<mcbf::ControllerStatus>(s)), R.status_counts[s]);
  std::fprintf(stderr,
               "\nfail-safes        by the final guard (filter answered, command replaced) %lld, first at step %lld",
               R.guard_fail_safes, R.first_guard_fail_safe_step);
  std::fprintf(stderr,
               "\ninjected          bad state %lld, bad time %lld, invalid obstacle %lld, overflow %lld, jitter %lld, "
               "random discs %lld (%lld moving, %lld too close), obstacles handed max %lld\n",
               R.inj_bad_state, R.inj_bad_time, R.inj_bad_obstacle, R.inj_overflow, R.inj_jitter, R.spawned,
               R.spawned_moving, R.spawn_rejected, R.handed_max);
  std::fprintf(stderr,
               "checks            bad state not flagged %lld, good state flagged %lld, recovery failures %lld of %lld, "
               "invalid obstacle not flagged %lld, overflow not flagged %lld\n",
               R.bad_state_not_flagged, R.good_state_flagged_invalid, R.recovery_failures, R.recovery_steps_checked,
               R.bad_obstacle_not_flagged, R.overflow_not_flagged);
  std::fprintf(stderr, "episodes          completed %lld, stalled %lld, diverged %lld, plant failures %lld\n",
               R.completed, R.stalled, R.diverged, R.plant_failures);
  std::fprintf(stderr,
               "contacts          %lld steps in %lld episodes (scenario %lld, random static %lld, moving %lld), min "
               "clearance %.3f m\n",
               R.contact_steps, R.episodes_with_contact, R.contact_scenario, R.contact_static, R.contact_moving,
               R.min_clearance);
  std::fprintf(stderr,
               "RSS (kB)          max %ld -> %ld, now %ld -> %ld, end of window 1 -> end of the last %ld -> %ld\n",
               R.rss_max_start, R.rss_max_end, R.rss_now_start, R.rss_now_end,
               R.window_rss.empty() ? -1L : R.window_rss.front(), R.window_rss.empty() ? -1L : R.window_rss.back());
  if (!R.exception.empty()) std::fprintf(stderr, "EXCEPTION at step %lld: %s\n", R.exception_step, R.exception.c_str());
  std::fprintf(stderr, "%s\n", ok ? "soak: every invariant held" : "soak: INVARIANT BROKEN (see above)");
  return ok ? 0 : 1;
}

template <class Model>
int run(const Options& opt, const std::vector<mcbf::Scenario>& scenarios, const std::vector<std::string>& names) {
  std::vector<std::unique_ptr<Track<Model>>> tracks;
  tracks.reserve(scenarios.size());
  for (const auto& s : scenarios) tracks.push_back(std::make_unique<Track<Model>>(s));
  std::vector<TraceRow> trace(opt.trace_out.empty() ? 0 : opt.steps);
  const std::string load_before = load_average();
  const Results R = soak<Model>(opt, tracks, trace);
  return report(opt, R, names, load_before, tracks[0]->controller.period(), trace);
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  if (opt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(opt.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      std::fprintf(stderr, "soak: cannot pin to cpu %d (ignored)\n", opt.cpu);
  }
  try {
    const std::vector<std::string> names = split(opt.scenario_names);
    if (names.empty()) usage_error("--scenario: no scenario named");
    std::vector<mcbf::Scenario> scenarios;
    for (const auto& n : names) {
      const std::string path =
          n.find('/') != std::string::npos || n.find(".toml") != std::string::npos ? n : opt.dir + "/" + n + ".toml";
      scenarios.push_back(mcbf::load_scenario(path));
    }
    if (opt.model == "msttr") return run<mcbf::Msttr>(opt, scenarios, names);
    return run<mcbf::Ssttr>(opt, scenarios, names);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "soak: %s\n", e.what());
    return 2;
  }
}
