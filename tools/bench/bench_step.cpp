// The control-step benchmark behind `mcbf bench`: everything that must be timed without Python in
// the loop, written as one JSON document on stdout (or --json FILE).
//
//   bench_step --scenarios DIR [--steps 100000] [--repeats 3] [--qp-instances 400] [--qp-out FILE]
//
// 1. Simulates scenarios/turn90.toml and cluttered.toml (MSTTR, multi-CBF, N = 5) with
//    mcbf::simulate and reports the wall time of each whole run and its real-time factor.
// 2. Records the state and obstacles at every control step of those runs, then replays them through
//    a fresh Controller::step() (reference sampling, linearise, condense, MPC QP, barrier rows,
//    safety QP) until --steps steps have been timed, --repeats times. Three loads: turn90
//    (2 obstacles), cluttered (8) and a synthetic 16 (cluttered's 8 plus 8 discs beside its path).
//    Each step is timed with the steady clock around step() and heap allocations are counted
//    over the timed loop with cpp/testing/allocation_counter.hpp (global operator new + glibc
//    malloc interposed). That counter replaces the process's allocator, which is why this is a
//    separate executable and not part of the Python module.
// 3. Records the MPC QP and the (hard) safety QP of each replayed step — the very data the
//    controller handed to its solver — and times mcbf's QpSolver alone on them, warm-started in
//    sequence as in the loop (the safety QP also reuses its H factorisation, as the filter does).
//    The instances and mcbf's solutions go to --qp-out for the Python side to solve with DAQP,
//    quadprog, OSQP and proxsuite on the same data.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <time.h>

#include "allocation_counter.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/realtime.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/sim/simulator.hpp"
#include "percentiles.hpp"

namespace {

using Model = mcbf::Msttr;
constexpr int kCapacity = mcbf::kObstacleCapacity;
constexpr int kHorizon = 5;
using Ctrl = mcbf::Controller<Model, kCapacity, kHorizon>;
using Clock = std::chrono::steady_clock;

struct Recorded {
  std::string name;
  std::vector<double> t;
  std::vector<Model::State> x;
  std::vector<std::vector<mcbf::Obstacle>> obstacles;
  double sim_s = 0.0, duration_s = 0.0;
};

/// One closed-loop run, timed, and its control-step states and obstacles.
Recorded record(const mcbf::Scenario& s) {
  Recorded r;
  r.name = s.name;
  const auto t0 = Clock::now();
  const mcbf::SimulationLog log = mcbf::simulate<Model, kCapacity>(s, s.safety.scheme);
  r.sim_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.duration_s = s.simulation.duration;
  const int M = static_cast<int>(log.control_t.size());
  const int K = static_cast<int>(log.t.size());
  const int per = M > 1 ? (K - 1) / (M - 1) : 1;
  for (int m = 0; m < M; ++m) {
    const int k = std::min(m * per, K - 1);
    r.t.push_back(log.control_t[m]);
    r.x.emplace_back(log.x.row(k).transpose());
    std::vector<mcbf::Obstacle> obs(log.num_obstacles);
    for (int j = 0; j < log.num_obstacles; ++j) {
      obs[j] = s.obstacles[j];  // velocities kept: the controller sees what the simulator gave it
      obs[j].x = log.obstacles(k, 3 * j);
      obs[j].y = log.obstacles(k, 3 * j + 1);
      obs[j].radius = log.obstacles(k, 3 * j + 2);
    }
    r.obstacles.push_back(std::move(obs));
  }
  return r;
}

/// Eight more discs for the synthetic 16-obstacle load: beside the recorded path, 7 m to its left
/// every eighth of the way, so that they are near enough to be filtered against but not hit.
Recorded with_extra_obstacles(const Recorded& base, const mcbf::Scenario& s) {
  Recorded r = base;
  r.name = base.name + "+8";
  const int M = static_cast<int>(base.x.size());
  std::vector<mcbf::Obstacle> extra;
  for (int j = 0; j < 8; ++j) {
    const Model::State& x = base.x[std::min(M - 1, (2 * j + 1) * M / 16)];
    const double th = x[Model::kTheta];
    mcbf::Obstacle o = s.obstacles.empty() ? mcbf::Obstacle{} : s.obstacles[0];
    o.x = x[Model::kX1] - 7.0 * std::sin(th);
    o.y = x[Model::kY1] + 7.0 * std::cos(th);
    o.vx = o.vy = 0.0;
    o.radius = 1.0;
    extra.push_back(o);
  }
  for (auto& obs : r.obstacles) obs.insert(obs.end(), extra.begin(), extra.end());
  return r;
}

using mcbf::bench::json;
using mcbf::bench::Percentiles;
using mcbf::bench::percentiles;

std::string num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

template <class M>
std::string matrix(const M& m, int rows, int cols) {
  std::string s = "[";
  for (int i = 0; i < rows; ++i) {
    s += i ? ", [" : "[";
    for (int j = 0; j < cols; ++j) s += (j ? ", " : "") + num(m(i, j));
    s += "]";
  }
  return s + "]";
}

template <class V>
std::string vec(const V& v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

template <class P>
std::string problem_json(const P& p) {
  const int n = p.num_vars, m = p.num_rows;
  return "{\"H\": " + matrix(p.H, n, n) + ", \"g\": " + vec(p.g, n) + ", \"lb\": " + vec(p.lb, n) +
         ", \"ub\": " + vec(p.ub, n) + ", \"C\": " + matrix(p.C, m, n) + ", \"l\": " + vec(p.l, m) +
         ", \"u\": " + vec(p.u, m);
}

using MpcProblem = Ctrl::Mpc::Problem;
using SafetyProblem = Ctrl::Filter::Problem;

/// The hard safety QP the filter solved, rebuilt from its result exactly as SafetyFilter::solve
/// builds it: unit-norm rows a/|a| w <= b/|a|, W = diag(weights), |w| <= affine_input_max.
SafetyProblem safety_problem(const Ctrl& c) {
  SafetyProblem p;
  const auto& res = c.filter_result();
  const auto& cfg = c.filter().config();
  const Model::Input wmax = c.model().affine_input_max();
  p.num_vars = Model::kNu;
  p.H.setZero();
  for (int i = 0; i < Model::kNu; ++i) {
    const double w = cfg.weights.empty() ? 1.0 : cfg.weights[i];
    p.H(i, i) = w;
    p.g[i] = -w * res.w_nom[i];
    p.lb[i] = -wmax[i];
    p.ub[i] = wmax[i];
  }
  int nr = 0;
  for (int i = 0; i < res.num_barriers; ++i) {
    const double n = res.barriers[i].a.norm();
    if (n == 0.0) continue;
    for (int l = 0; l < Model::kNu; ++l) p.C(nr, l) = res.barriers[i].a[l] / n;
    p.u[nr] = res.barriers[i].b / n;
    p.l[nr] = -std::numeric_limits<double>::infinity();
    ++nr;
  }
  p.num_rows = nr;
  return p;
}

struct Replay {
  std::string name;
  int obstacles = 0;
  std::vector<Percentiles> repeats;
  Percentiles pooled{}, mpc{}, filter{};
  /// The filter's parts (SafetyResult): its QP(s) and the backup check of the answer.
  Percentiles filter_qp{}, backup{};
  Percentiles unpreempted{};  ///< the steps <= 1 ms
  /// The steps without and with detour look-ahead work (Command::lookahead_samples), and what one
  /// look-ahead sample costs: (Σ time of the steps with samples − their count × the plain p50) / Σ samples.
  Percentiles plain{}, with_lookahead{};
  /// The first step after each of the replay's resets (its start again: a search of the whole path,
  /// no warm start), apart from both: one in every run's length of steps, an artefact of replaying.
  Percentiles after_reset{};
  long long reset_steps = 0;
  long long lookahead_steps = 0, lookahead_samples = 0;
  double us_per_lookahead_sample = 0.0;
  /// detour.deferred: the plan() calls that did work, after the step (not part of its time).
  Percentiles plan{};
  long long plan_calls = 0, plan_samples = 0;
  bool deferred = false;
  std::size_t allocations = 0;
  long long steps = 0;
  long involuntary_switches = 0;  ///< the kernel took the core away during the timed loops
  long steps_over_1ms = 0;        ///< steps that took > 1 ms (a preemption, not the controller)
  int status_counts[mcbf::kNumControllerStatuses] = {};
};

/// Replays the recorded steps through a fresh controller until `steps` steps have been timed.
Replay replay(const Recorded& r, const mcbf::Scenario& s, long long steps, int repeats, bool realtime,
              const std::string& name = "") {
  Replay out;
  out.name = name.empty() ? r.name : name;
  out.obstacles = r.obstacles.empty() ? 0 : static_cast<int>(r.obstacles[0].size());
  Ctrl c(s, s.safety.scheme);
  out.deferred = c.deferred_planning();
  const int M = static_cast<int>(r.x.size());
  std::vector<double> times(steps), all, mpc_us, filter_us, filter_qp_us, backup_us, plain, looked, plan_us,
      after_reset;
  long long plan_samples = 0;
  std::vector<int> samples(steps);
  long long sample_sum = 0;
  mpc_us.reserve(steps);
  filter_us.reserve(steps);
  filter_qp_us.reserve(steps);
  backup_us.reserve(steps);
  plan_us.reserve(steps * repeats);  // filled inside the counted loop: it must not grow there
  auto last_pause = Clock::now();
  for (int rep = 0; rep < repeats; ++rep) {
    c.reset();
    mpc_us.clear();
    filter_us.clear();
    filter_qp_us.clear();
    backup_us.clear();
    int m = 0;
    std::size_t allocations = 0;
    rusage before{}, after{};
    getrusage(RUSAGE_THREAD, &before);
    {
      mcbf::test::AllocationCounter counter;
      for (long long i = 0; i < steps; ++i) {
        if (m == M) {  // time goes back to the start of the run: forget the warm starts
          m = 0;
          c.reset();
        }
        const mcbf::ObstacleView view{r.obstacles[m].data(), static_cast<int>(r.obstacles[m].size())};
        const auto t0 = Clock::now();
        const auto& cmd = c.step(r.t[m], r.x[m], view);
        const auto t1 = Clock::now();
        times[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
        // Under SCHED_FIFO the kernel throttles a real-time task that keeps its core for more than
        // sched_rt_runtime_us of every second (0.95 s): a 50 ms stall that is the kernel's, not the
        // step's. A controller sleeps between its periods; the loop does too, 0.5 ms every 5 ms.
        if (realtime && t1 - last_pause > std::chrono::milliseconds(5)) {
          const timespec pause{0, 500000};
          nanosleep(&pause, nullptr);
          last_pause = Clock::now();
        }
        samples[i] = m == 0 ? -1 : cmd.lookahead_samples;  // -1: the first step after a reset
        // detour.deferred: the look-ahead after the command, timed apart from the step.
        const auto p0 = Clock::now();
        const int planned = c.plan();
        if (planned > 0) {
          plan_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - p0).count());
          plan_samples += planned;
        }
        if (cmd.mpc_ran) mpc_us.push_back(cmd.mpc_time_us);
        filter_us.push_back(cmd.filter_time_us);
        if (cmd.filtered) {
          filter_qp_us.push_back(c.filter_result().qp_time * 1e6);
          backup_us.push_back(c.filter_result().backup_time * 1e6);
        }
        if (rep == 0) ++out.status_counts[static_cast<int>(cmd.status)];
        ++m;
      }
      allocations = counter.count();
    }
    getrusage(RUSAGE_THREAD, &after);
    out.involuntary_switches += after.ru_nivcsw - before.ru_nivcsw;
    for (double d : times) out.steps_over_1ms += d > 1000.0;
    for (long long i = 0; i < steps; ++i) {
      if (samples[i] < 0) {
        after_reset.push_back(times[i]);
        continue;
      }
      (samples[i] > 0 ? looked : plain).push_back(times[i]);
      sample_sum += samples[i];
    }
    out.allocations += allocations;
    out.repeats.push_back(percentiles(times));
    all.insert(all.end(), times.begin(), times.end());
  }
  out.steps = steps;
  out.pooled = percentiles(all);
  std::vector<double> kept;
  kept.reserve(all.size());
  for (double d : all)
    if (d <= 1000.0) kept.push_back(d);
  out.unpreempted = percentiles(kept);
  out.plain = percentiles(plain);
  out.after_reset = percentiles(after_reset);
  out.reset_steps = static_cast<long long>(after_reset.size());
  out.lookahead_steps = static_cast<long long>(looked.size());
  out.lookahead_samples = sample_sum;
  if (!looked.empty()) {
    out.with_lookahead = percentiles(looked);
    double extra = 0.0;
    for (double d : looked) extra += d - out.plain.p50;
    out.us_per_lookahead_sample = sample_sum > 0 ? extra / static_cast<double>(sample_sum) : 0.0;
  }
  out.mpc = percentiles(mpc_us);
  out.plan_calls = static_cast<long long>(plan_us.size());
  out.plan_samples = plan_samples;
  if (!plan_us.empty()) out.plan = percentiles(plan_us);
  out.filter = percentiles(filter_us);
  out.filter_qp = percentiles(filter_qp_us);
  out.backup = percentiles(backup_us);
  return out;
}

struct QpRecord {
  std::vector<MpcProblem> mpc;
  std::vector<SafetyProblem> safety;
  std::vector<int> mpc_step, safety_step;  // which replayed step each came from (pairs them up)
  int steps = 0;
};

/// The QPs of the first `limit` steps of each recorded run, as the controller built them.
void record_qps(const Recorded& r, const mcbf::Scenario& s, int limit, QpRecord& q) {
  Ctrl c(s, s.safety.scheme);
  const int M = std::min<int>(limit, static_cast<int>(r.x.size()));
  for (int m = 0; m < M; ++m) {
    const mcbf::ObstacleView view{r.obstacles[m].data(), static_cast<int>(r.obstacles[m].size())};
    const auto& cmd = c.step(r.t[m], r.x[m], view);
    if (cmd.mpc_ran && cmd.mpc_status == mcbf::MpcStatus::kOk) {
      q.mpc.push_back(c.mpc().problem());
      q.mpc_step.push_back(q.steps);
    }
    if (cmd.filtered && cmd.filter_status == mcbf::SafetyStatus::kOk) {
      q.safety.push_back(safety_problem(c));
      q.safety_step.push_back(q.steps);
    }
    ++q.steps;
  }
}

struct QpTiming {
  std::vector<Percentiles> by_mode;  // cold, warm[, warm+factorisation]
  std::vector<std::string> modes;
  std::vector<std::vector<double>> solutions;
  std::vector<int> iterations;
  int failures = 0;
};

/// Times mcbf's solver alone on the instances, `passes` times over: cold, warm-started (both
/// factorise H inside the solve) and warm with H factorised beforehand (outside the timer — what the
/// safety filter does with its constant H, and the like-for-like of DAQP's solve_time).
template <int NV, int NR>
QpTiming time_qps(const std::vector<mcbf::QpProblem<NV, NR>>& qps, const mcbf::QpSettings& base, int passes) {
  QpTiming out;
  for (int mode = 0; mode < 3; ++mode) {
    mcbf::QpSettings st = base;
    st.warm_start = mode > 0;
    mcbf::QpSolver<NV, NR> solver(st);
    mcbf::QpFactorization<NV> f;
    std::vector<double> t;
    for (int pass = 0; pass < passes; ++pass) {
      solver.reset_warm_start();
      for (const auto& p : qps) {
        mcbf::QpStatus status;
        if (mode == 2) f.compute(p.H, p.num_vars);  // outside the timer: like a solver whose setup holds it
        const auto t0 = Clock::now();
        if (mode == 2) {
          status = solver.solve(p, f);
        } else {
          status = solver.solve(p);
        }
        const auto t1 = Clock::now();
        t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        if (pass == 0 && mode == 1) {
          if (status != mcbf::QpStatus::kOptimal) ++out.failures;
          out.iterations.push_back(solver.iterations());
          std::vector<double> x(p.num_vars);
          for (int i = 0; i < p.num_vars; ++i) x[i] = solver.solution()[i];
          out.solutions.push_back(std::move(x));
        }
      }
    }
    out.by_mode.push_back(percentiles(t));
    out.modes.emplace_back(mode == 0 ? "cold" : mode == 1 ? "warm" : "warm_prefactorised");
  }
  return out;
}

std::string timing_json(const QpTiming& q) {
  std::string s = "{";
  for (std::size_t i = 0; i < q.modes.size(); ++i) s += (i ? ", \"" : "\"") + q.modes[i] + "\": " + json(q.by_mode[i]);
  return s + ", \"failures\": " + std::to_string(q.failures) + "}";
}

template <class P>
void write_instances(std::FILE* f, const char* key, const std::vector<P>& qps, const std::vector<int>& steps,
                     const QpTiming& t, bool last) {
  std::fprintf(f, "\"%s\": [\n", key);
  for (std::size_t i = 0; i < qps.size(); ++i) {
    const std::string s = problem_json(qps[i]) + ", \"x_mcbf\": " + vec(t.solutions[i], qps[i].num_vars) +
                          ", \"iterations\": " + std::to_string(t.iterations[i]) +
                          ", \"step\": " + std::to_string(steps[i]) + "}";
    std::fprintf(f, "%s%s\n", s.c_str(), i + 1 < qps.size() ? "," : "");
  }
  std::fprintf(f, "]%s\n", last ? "" : ",");
}

constexpr const char* kUsage =
    "usage: mcbf-bench-step [--scenarios DIR] [--steps N] [--repeats R] [--qp-instances N] [--qp-passes P]\n"
    "                       [--qp-out FILE] [--json FILE] [--rt-priority P]\n"
    "Times the control step on turn90 and cluttered (DIR/turn90.toml, DIR/cluttered.toml; default DIR:\n"
    "scenarios) and the QPs of recorded steps; `mcbf bench` runs it and prints the table.\n";

/// The value of flag `name`, else `fallback`; refuses (exit 2) a flag it does not know or one
/// without its value, and prints the usage for --help (exit 0), so that a typo never starts a
/// benchmark of several minutes with the defaults.
const char* arg(int argc, char** argv, const char* name, const char* fallback) {
  static const char* const known[] = {"--scenarios", "--steps",  "--repeats", "--qp-instances",
                                      "--qp-passes", "--qp-out", "--json",    "--rt-priority"};
  const char* value = fallback;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    const bool is_known =
        std::any_of(std::begin(known), std::end(known), [&](const char* k) { return std::strcmp(argv[i], k) == 0; });
    if (!is_known || i + 1 >= argc) {
      std::fprintf(stderr, "mcbf-bench-step: %s: %s\n%s", argv[i], is_known ? "missing value" : "unknown option",
                   kUsage);
      std::exit(2);
    }
    if (std::strcmp(argv[i], name) == 0) value = argv[i + 1];
    ++i;
  }
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = arg(argc, argv, "--scenarios", "scenarios");
  const long long steps = std::atoll(arg(argc, argv, "--steps", "100000"));
  const int repeats = std::atoi(arg(argc, argv, "--repeats", "3"));
  const int qp_limit = std::atoi(arg(argc, argv, "--qp-instances", "400"));
  const int qp_passes = std::atoi(arg(argc, argv, "--qp-passes", "5"));
  const std::string qp_out = arg(argc, argv, "--qp-out", "");
  const std::string json_out = arg(argc, argv, "--json", "");
  // SCHED_FIFO for the timed loops (the caller pins the process): a real-time controller's own
  // scheduling, so that the tail is the step's and not the kernel's other tasks'.
  mcbf::RealtimeOptions realtime;
  realtime.fifo_priority = std::atoi(arg(argc, argv, "--rt-priority", "0"));
  if (realtime.fifo_priority != 0) {
    const mcbf::RealtimeOutcome rt = mcbf::apply_realtime(realtime);
    if (!rt.ok) {
      std::fprintf(stderr, "mcbf-bench-step: %s\n", rt.error.c_str());
      return 3;
    }
  }
  try {
    const mcbf::Scenario turn90 = mcbf::load_scenario(dir + "/turn90.toml");
    const mcbf::Scenario cluttered = mcbf::load_scenario(dir + "/cluttered.toml");
    for (const auto* s : {&turn90, &cluttered}) {
      if (s->model != mcbf::ModelKind::kMsttr || s->mpc.horizon != kHorizon) {
        std::fprintf(stderr, "bench_step: %s: expected model = msttr and mpc.horizon = %d\n", s->source.c_str(),
                     kHorizon);
        return 2;
      }
    }
    const Recorded r_turn = record(turn90);
    const Recorded r_clut = record(cluttered);
    const Recorded r_16 = with_extra_obstacles(r_clut, cluttered);

    std::vector<Replay> replays;
    const bool rt = realtime.fifo_priority > 0;
    replays.push_back(replay(r_turn, turn90, steps, repeats, rt));
    replays.push_back(replay(r_clut, cluttered, steps, repeats, rt));
    replays.push_back(replay(r_16, cluttered, steps, repeats, rt));
    // The same 8-obstacle steps with the look-ahead inside the step (detour.deferred = false), for
    // comparison: by default it runs after the command (timed apart, plan_us), and the step is what
    // a vehicle waits for.
    mcbf::Scenario inline_lookahead = cluttered;
    inline_lookahead.detour.deferred = false;
    replays.push_back(replay(r_clut, inline_lookahead, steps, repeats, rt, "cluttered inline"));

    QpRecord qps;
    record_qps(r_turn, turn90, qp_limit / 2, qps);
    record_qps(r_clut, cluttered, qp_limit - qp_limit / 2, qps);
    Ctrl probe(cluttered, cluttered.safety.scheme);
    const QpTiming t_mpc = time_qps(qps.mpc, probe.mpc().settings().qp, qp_passes);
    const QpTiming t_safety = time_qps(qps.safety, probe.filter().config().qp, qp_passes);

    std::string j = "{\n\"scheduling\": \"" + mcbf::describe_realtime(realtime) +
                    "\", \"steps_per_repeat\": " + std::to_string(steps) + ", \"repeats\": " + std::to_string(repeats) +
                    ",\n\"sim\": {";
    bool first = true;
    for (const Recorded* r : {&r_turn, &r_clut}) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s\"%s\": {\"wall_s\": %.6f, \"duration_s\": %.3f, \"control_steps\": %zu}",
                    first ? "" : ", ", r->name.c_str(), r->sim_s, r->duration_s, r->x.size());
      j += buf;
      first = false;
    }
    j += "},\n\"full_step\": {";
    for (std::size_t i = 0; i < replays.size(); ++i) {
      const Replay& rp = replays[i];
      j += (i ? ",\n  \"" : "\n  \"") + rp.name + "\": {\"obstacles\": " + std::to_string(rp.obstacles) +
           ", \"steps\": " + std::to_string(rp.steps) + ", \"allocations\": " + std::to_string(rp.allocations) +
           ", \"involuntary_switches\": " + std::to_string(rp.involuntary_switches) +
           ", \"steps_over_1ms\": " + std::to_string(rp.steps_over_1ms) + ", \"us\": " + json(rp.pooled) +
           ", \"us_below_1ms\": " + json(rp.unpreempted) + ", \"mpc_us\": " + json(rp.mpc) +
           ", \"filter_us\": " + json(rp.filter) + ", \"filter_qp_us\": " + json(rp.filter_qp) +
           ", \"backup_us\": " + json(rp.backup) + ", \"plain_us\": " + json(rp.plain) +
           ", \"after_reset_us\": " + json(rp.after_reset) + ", \"reset_steps\": " + std::to_string(rp.reset_steps) +
           (rp.lookahead_steps > 0 ? ", \"lookahead_us\": " + json(rp.with_lookahead) : std::string()) +
           ", \"lookahead_steps\": " + std::to_string(rp.lookahead_steps) +
           ", \"lookahead_samples\": " + std::to_string(rp.lookahead_samples) +
           ", \"us_per_lookahead_sample\": " + num(rp.us_per_lookahead_sample) +
           ", \"deferred\": " + (rp.deferred ? "true" : "false") +
           (rp.plan_calls > 0 ? ", \"plan_us\": " + json(rp.plan) : std::string()) +
           ", \"plan_calls\": " + std::to_string(rp.plan_calls) +
           ", \"plan_samples\": " + std::to_string(rp.plan_samples) + ", \"repeats_us\": [";
      for (std::size_t k = 0; k < rp.repeats.size(); ++k) j += (k ? ", " : "") + json(rp.repeats[k]);
      j += "], \"status_counts\": {";
      bool f2 = true;
      for (int st = 0; st < mcbf::kNumControllerStatuses; ++st) {
        if (!rp.status_counts[st]) continue;
        j += std::string(f2 ? "\"" : ", \"") + mcbf::to_string(static_cast<mcbf::ControllerStatus>(st)) +
             "\": " + std::to_string(rp.status_counts[st]);
        f2 = false;
      }
      j += "}}";
    }
    j += "},\n\"qp\": {\"mpc\": {\"instances\": " + std::to_string(qps.mpc.size()) +
         ", \"passes\": " + std::to_string(qp_passes) + ", \"us\": " + timing_json(t_mpc) +
         "}, \"safety\": {\"instances\": " + std::to_string(qps.safety.size()) +
         ", \"passes\": " + std::to_string(qp_passes) + ", \"us\": " + timing_json(t_safety) + "}}\n}\n";
    std::FILE* out = json_out.empty() ? stdout : std::fopen(json_out.c_str(), "w");
    if (!out) {
      std::fprintf(stderr, "bench_step: cannot write %s\n", json_out.c_str());
      return 2;
    }
    std::fputs(j.c_str(), out);
    if (out != stdout) std::fclose(out);
    if (!qp_out.empty()) {
      std::FILE* f = std::fopen(qp_out.c_str(), "w");
      if (!f) {
        std::fprintf(stderr, "bench_step: cannot write %s\n", qp_out.c_str());
        return 2;
      }
      std::fprintf(f, "{\n");
      write_instances(f, "mpc", qps.mpc, qps.mpc_step, t_mpc, false);
      write_instances(f, "safety", qps.safety, qps.safety_step, t_safety, true);
      std::fprintf(f, "}\n");
      std::fclose(f);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_step: %s\n", e.what());
    return 2;
  }
  return 0;
}
