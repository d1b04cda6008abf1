// Safety-filter timings: the whole filter() step (rows + QP), evaluate() (the AD and the rows
// only) and the QP share, for the MSTTR and the SSTTR with 8 obstacles (8 × 2 point barriers plus
// the state limits), over a fixed set of random scenes near the vehicle, cycled so that the warm
// start and branch predictors see a realistic mix. After the Google Benchmark table, a latency
// distribution (median / p99 / max of single calls, steady_clock) is printed.
//
//   build/dev-NAME/bench_safety_filter [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

constexpr int kObstacles = 8;
constexpr int kScenes = 256;

template <class Model>
struct Scenes {
  std::vector<typename Model::State> x;
  std::vector<typename Model::Input> u;
  std::vector<std::array<mcbf::Obstacle, kObstacles>> obstacles;
};

template <class Model>
Scenes<Model> make_scenes(const Model& model, int num_obstacles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Scenes<Model> s;
  for (int k = 0; k < kScenes; ++k) {
    typename Model::State x = Model::State::Zero();
    const double heading = 3 * u(rng);
    if constexpr (Model::kNx == 8) {
      x << 0, 0, 4 + 2 * u(rng), 0.5 * u(rng), heading, 0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng);
    } else {
      x << 0, 0, 4 + 2 * u(rng), heading, 0.3 * u(rng);
    }
    s.x.push_back(x);
    s.u.push_back(model.input_max().cwiseProduct(Model::Input::NullaryExpr([&] { return 0.5 * u(rng); })));
    std::array<mcbf::Obstacle, kObstacles> o{};
    for (int i = 0; i < num_obstacles; ++i) {
      const double d = 12 + 25 * (u(rng) + 1) / 2, b = heading + 1.2 * u(rng);
      o[i] = mcbf::Obstacle{d * std::cos(b), d * std::sin(b), 0.5 + 0.5 * (u(rng) + 1), 0.3 * u(rng), 0.3 * u(rng)};
    }
    s.obstacles.push_back(o);
  }
  return s;
}

template <class Model>
void BM_Filter(benchmark::State& state) {
  const Model model;
  mcbf::SafetyFilter<Model, mcbf::kObstacleCapacity> filter(model, mcbf::default_config(model));
  typename mcbf::SafetyFilter<Model, mcbf::kObstacleCapacity>::Result result;
  const int n = static_cast<int>(state.range(0));
  const Scenes<Model> s = make_scenes(model, n);
  int k = 0, relaxed = 0, active = 0, iterations = 0;
  double qp = 0;
  for (auto _ : state) {
    filter.filter(s.x[k], mcbf::ObstacleView{s.obstacles[k].data(), n}, s.u[k], result);
    benchmark::DoNotOptimize(result.u_safe);
    relaxed += result.relaxed;
    active += result.num_active_rows > 0;
    iterations += result.qp_iterations;
    qp += result.qp_time;
    k = (k + 1) % kScenes;
  }
  const double calls = static_cast<double>(state.iterations());
  state.counters["barriers"] = result.num_barriers;
  state.counters["active%"] = 100.0 * active / calls;
  state.counters["relaxed%"] = 100.0 * relaxed / calls;
  state.counters["qp_iter"] = iterations / calls;
  state.counters["qp_us"] = 1e6 * qp / calls;
}

template <class Model>
void BM_Evaluate(benchmark::State& state) {
  const Model model;
  mcbf::SafetyFilter<Model, mcbf::kObstacleCapacity> filter(model, mcbf::default_config(model));
  typename mcbf::SafetyFilter<Model, mcbf::kObstacleCapacity>::Result result;
  const int n = static_cast<int>(state.range(0));
  const Scenes<Model> s = make_scenes(model, n);
  int k = 0;
  for (auto _ : state) {
    filter.evaluate(s.x[k], mcbf::ObstacleView{s.obstacles[k].data(), n}, result);
    benchmark::DoNotOptimize(result.barriers[0].b);
    k = (k + 1) % kScenes;
  }
}

template <class Model>
void BM_FlowSeries(benchmark::State& state) {
  const Model model;
  typename Model::State x = Model::State::Zero();
  x[2] = 4.0;
  typename mcbf::FlowSeries<Model, 3>::State xs;
  for (auto _ : state) {
    mcbf::propagate_flow<3>(model, x, xs);
    benchmark::DoNotOptimize(xs[0].c[3].v);
  }
}

BENCHMARK_TEMPLATE(BM_Filter, mcbf::Msttr)->Arg(1)->Arg(8)->Arg(mcbf::kObstacleCapacity);
BENCHMARK_TEMPLATE(BM_Filter, mcbf::Ssttr)->Arg(1)->Arg(8)->Arg(mcbf::kObstacleCapacity);
BENCHMARK_TEMPLATE(BM_Evaluate, mcbf::Msttr)->Arg(8);
BENCHMARK_TEMPLATE(BM_Evaluate, mcbf::Ssttr)->Arg(8);
BENCHMARK_TEMPLATE(BM_FlowSeries, mcbf::Msttr);
BENCHMARK_TEMPLATE(BM_FlowSeries, mcbf::Ssttr);

template <class Model>
void latency_table(const char* name) {
  const Model model;
  mcbf::SafetyFilter<Model, mcbf::kObstacleCapacity> filter(model, mcbf::default_config(model));
  typename mcbf::SafetyFilter<Model, mcbf::kObstacleCapacity>::Result result;
  const Scenes<Model> s = make_scenes(model, kObstacles);
  std::vector<double> total, qp;
  for (int rep = 0; rep < 40; ++rep)
    for (int k = 0; k < kScenes; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      filter.filter(s.x[k], mcbf::ObstacleView{s.obstacles[k].data(), kObstacles}, s.u[k], result);
      total.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e6);
      qp.push_back(result.qp_time * 1e6);
    }
  auto stats = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return std::array<double, 3>{v[v.size() / 2], v[static_cast<std::size_t>(0.99 * (v.size() - 1))], v.back()};
  };
  const auto t = stats(total), q = stats(qp);
  std::printf(
      "%-6s 8 obstacles, %zu calls: filter() median %.2f us, p99 %.2f us, max %.2f us | QP median %.2f us, p99 %.2f "
      "us\n",
      name, total.size(), t[0], t[1], t[2], q[0], q[1]);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  latency_table<mcbf::Msttr>("msttr");
  latency_table<mcbf::Ssttr>("ssttr");
  return 0;
}
