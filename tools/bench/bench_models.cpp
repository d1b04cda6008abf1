// Micro-benchmarks of the foundation: model evaluation, RK4, linearisation, footprint geometry.
// Run: build/<tree>/bench_models [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include "mcbf/model/geometry.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/linearize.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

mcbf::Msttr::State msttr_state() {
  mcbf::Msttr::State x;
  x << 12.0, -3.0, 4.0, 0.3, 0.7, 0.2, 0.3, -0.25;
  return x;
}
mcbf::Ssttr::State ssttr_state() {
  mcbf::Ssttr::State x;
  x << -5.0, 8.0, 3.0, -1.2, -0.3;
  return x;
}
template <class Model>
typename Model::State state();
template <>
mcbf::Msttr::State state<mcbf::Msttr>() {
  return msttr_state();
}
template <>
mcbf::Ssttr::State state<mcbf::Ssttr>() {
  return ssttr_state();
}

template <class Model>
void BM_Dynamics(benchmark::State& st) {
  const Model model;
  typename Model::State x = state<Model>();
  const typename Model::Input u = Model::Input::Constant(0.1);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(model.template dynamics<double>(x, u));
  }
}

template <class Model>
void BM_Jacobians(benchmark::State& st) {
  const Model model;
  typename Model::State x = state<Model>();
  const typename Model::Input u = Model::Input::Constant(0.1);
  typename Model::StateMatrix dfdx;
  typename Model::InputMatrix dfdu;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    model.jacobians(x, u, dfdx, dfdu);
    benchmark::DoNotOptimize(dfdx);
    benchmark::DoNotOptimize(dfdu);
  }
}

template <class Model>
void BM_Rk4Step(benchmark::State& st) {
  const Model model;
  typename Model::State x = state<Model>();
  const typename Model::Input u = Model::Input::Constant(0.1);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(mcbf::rk4_step(model, x, u, 0.01));
  }
}

// One control period of the paper (T_s = 0.2 s) in 20 checked substeps of 10 ms.
template <class Model>
void BM_IntegratePeriod(benchmark::State& st) {
  const Model model;
  typename Model::State x = state<Model>(), out;
  const typename Model::Input u = Model::Input::Constant(0.1);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(mcbf::integrate(model, x, u, 0.2, 0.01, out));
    benchmark::DoNotOptimize(out);
  }
}

template <class Model>
void BM_Linearize(benchmark::State& st) {
  const Model model;
  typename Model::State x = state<Model>();
  const typename Model::Input u = Model::Input::Constant(0.1);
  mcbf::DiscreteLtv<Model> ltv;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(mcbf::linearize(model, x, u, 0.2, ltv));
    benchmark::DoNotOptimize(ltv);
  }
}

void BM_SignedDistance(benchmark::State& st) {
  mcbf::Pose2<double> pose{1.0, 2.0, 0.3};
  const mcbf::Footprint fp{};
  const mcbf::Obstacle ob{6.0, 4.0, 1.0};
  for (auto _ : st) {
    benchmark::DoNotOptimize(pose);
    benchmark::DoNotOptimize(mcbf::signed_distance(pose, fp, ob));
  }
}

// Both bodies against 10 obstacles: a per-step collision metric.
void BM_MinClearance10(benchmark::State& st) {
  const mcbf::Msttr model;
  mcbf::Msttr::State x = msttr_state();
  mcbf::Obstacle obs[10];
  for (int i = 0; i < 10; ++i) obs[i] = mcbf::Obstacle{3.0 * i, 5.0 - i, 1.0};
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(mcbf::min_clearance(model, x, mcbf::ObstacleView{obs, 10}));
  }
}

}  // namespace

BENCHMARK_TEMPLATE(BM_Dynamics, mcbf::Msttr);
BENCHMARK_TEMPLATE(BM_Dynamics, mcbf::Ssttr);
BENCHMARK_TEMPLATE(BM_Jacobians, mcbf::Msttr);
BENCHMARK_TEMPLATE(BM_Jacobians, mcbf::Ssttr);
BENCHMARK_TEMPLATE(BM_Rk4Step, mcbf::Msttr);
BENCHMARK_TEMPLATE(BM_Rk4Step, mcbf::Ssttr);
BENCHMARK_TEMPLATE(BM_IntegratePeriod, mcbf::Msttr);
BENCHMARK_TEMPLATE(BM_IntegratePeriod, mcbf::Ssttr);
BENCHMARK_TEMPLATE(BM_Linearize, mcbf::Msttr);
BENCHMARK_TEMPLATE(BM_Linearize, mcbf::Ssttr);
BENCHMARK(BM_SignedDistance);
BENCHMARK(BM_MinClearance10);

BENCHMARK_MAIN();
