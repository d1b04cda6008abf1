// LTV-MPC: the condensed QP against a brute-force construction, closed loop, statuses, no allocation.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/tracking/mpc.hpp"
#include "turn90_path.hpp"

namespace mcbf {
namespace {

ReferenceConfig turn90() { return test::turn90_path(15.0); }

// Brute force: Γ column by column by simulating the linear model with unit input deviations, then
// H = Γᵀ W̄ Γ + R̄ and g = Γᵀ W̄ ξ − H U_r as dense products; rows from the simulated states.
template <class Model, int N>
void check_condensing(const LtvMpc<Model, N>& mpc, const typename Model::State& x0) {
  constexpr int nx = Model::kNx, nu = Model::kNu, nv = N * nu;
  const auto& res = mpc.result();
  const auto& s = mpc.settings();
  auto simulate = [&](const Eigen::Matrix<double, nv, 1>& U) {
    Eigen::Matrix<double, N * nx, 1> X;
    typename Model::State x = x0;
    for (int k = 0; k < N; ++k) {
      x = mpc.ltv(k).predict(x, U.template segment<nu>(k * nu));
      X.template segment<nx>(k * nx) = x;
    }
    return X;
  };
  Eigen::Matrix<double, nv, 1> Ur;
  for (int k = 0; k < N; ++k) Ur.template segment<nu>(k * nu) = res.reference_inputs.col(k);
  const auto X0 = simulate(Ur);
  Eigen::Matrix<double, N * nx, nv> G;
  for (int j = 0; j < nv; ++j) {
    Eigen::Matrix<double, nv, 1> U = Ur;
    U[j] += 1.0;
    G.col(j) = simulate(U) - X0;  // exact: the model is affine in U
  }
  // Dynamic: the dense N·nx × N·nx weight is what the library avoids (too big for the stack at N = 20).
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(N * nx, N * nx);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(nv, nv);
  Eigen::Matrix<double, N * nx, 1> Xr;
  for (int k = 0; k < N; ++k) {
    W.template block<nx, nx>(k * nx, k * nx) = k + 1 == N ? s.p : s.q;
    R.template block<nu, nu>(k * nu, k * nu) = s.r;
    Xr.template segment<nx>(k * nx) = res.reference_states.col(k + 1);
  }
  const Eigen::MatrixXd H = G.transpose() * W * G + R;
  const Eigen::VectorXd g = G.transpose() * W * (X0 - Xr) - H * Ur;
  const auto& qp = mpc.problem();
  EXPECT_LT((qp.H.topLeftCorner(nv, nv) - H).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + H.cwiseAbs().maxCoeff()));
  EXPECT_LT((qp.g.head(nv) - g).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + g.cwiseAbs().maxCoeff()));
  // State rows: C U − offset reproduces the simulated state entries for any U.
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  Eigen::Matrix<double, nv, 1> U;
  for (int j = 0; j < nv; ++j) U[j] = Ur[j] + n01(rng);
  const auto X = simulate(U);
  const auto xmax = mpc.model().state_max();
  int row = mpc.num_rate_rows();
  for (int k = 1; k <= N; ++k)
    for (int i = 0; i < nx; ++i) {
      if (!std::isfinite(xmax[i])) continue;
      const double cu = qp.C.row(row).head(nv).dot(U);
      // l = −xmax − offset, so C U − l − xmax = x_k,i.
      EXPECT_NEAR(cu - qp.l[row] - xmax[i], X[(k - 1) * nx + i], 1e-9) << k << " " << i;
      EXPECT_NEAR(qp.u[row] - qp.l[row], 2 * xmax[i], 1e-9);
      ++row;
    }
  EXPECT_EQ(row, qp.num_rows);
}

template <class Model, int N>
void run_closed_loop(const char* name, double rms_limit, bool consistent_offsets = false) {
  const Model model;
  const Reference<Model> ref(model, turn90());
  LtvMpcSettings<Model> settings;
  settings.consistent_offsets = consistent_offsets;
  LtvMpc<Model, N> mpc(model, settings);
  typename Model::State x = ref.state(0.0);
  x[Model::kY1] += 1.0;     // 1 m to the left of the path
  x[Model::kTheta] += 0.2;  // 0.2 rad heading error
  typename Model::Input u_prev = ref.input(0.0);
  const double ts = mpc.settings().ts;
  const int steps = static_cast<int>(std::ceil((ref.duration() + 5.0) / ts));
  double sq = 0.0;
  int count = 0;
  const auto xmax = model.state_max();
  const auto umax = model.input_max();
  std::size_t allocations = 0;
  test::AllocationCounter counter;
  for (int n = 0; n < steps; ++n) {
    const double t = n * ts;
    counter.reset();
    const auto& r = mpc.step(t, x, ref, n > 0 ? &u_prev : nullptr);
    allocations += counter.count();
    ASSERT_EQ(r.status, MpcStatus::kOk) << name << " t = " << t;
    if (n == 3 || n == 60) check_condensing(mpc, r.states.col(0));
    EXPECT_TRUE((r.u.cwiseAbs().array() <= umax.array() * (1 + 1e-9)).all()) << t;
    if (MpcModelTraits<Model>::kRateLimitedInput >= 0 && n > 0) {
      const int i = MpcModelTraits<Model>::kRateLimitedInput;
      EXPECT_LE(std::abs(r.u[i] - u_prev[i]), MpcModelTraits<Model>::rate_max(model) * ts * (1 + 1e-9) + 1e-12);
    }
    u_prev = r.u;
    ASSERT_EQ(integrate(model, x, r.u, ts, 0.01, x), IntegrateStatus::kOk);
    EXPECT_TRUE((x.cwiseAbs().array() <= xmax.array()).all()) << t;
    if (std::getenv("MPC_TRACE") && n % 5 == 0) {  // MPC_TRACE=1: print the tracking error every 1 s
      const auto xr = ref.state(t + ts);
      std::printf("%s t=%.1f ex=%.4f ey=%.4f v=%.3f vr=%.3f\n", name, t + ts, x[0] - xr[0], x[1] - xr[1], x[2], xr[2]);
    }
    if (t + ts > steps * ts - 10.0) {
      const auto xr = ref.state(t + ts);
      sq += std::pow(x[Model::kX1] - xr[Model::kX1], 2) + std::pow(x[Model::kY1] - xr[Model::kY1], 2);
      ++count;
    }
  }
  EXPECT_EQ(allocations, 0u);
  std::printf("%s: tractor RMS position error over the last 10 s: %.4f m\n", name, std::sqrt(sq / count));
  EXPECT_LT(std::sqrt(sq / count), rms_limit) << name;
}

TEST(LtvMpc, MsttrCondensingAndClosedLoop) { run_closed_loop<Msttr, 5>("msttr", 0.05); }
TEST(LtvMpc, SsttrCondensingAndClosedLoop) { run_closed_loop<Ssttr, 5>("ssttr", 0.05); }
// The paper's Euler offsets bias the tracking (mpc.hpp); the longer the horizon the more. With
// offsets consistent with the exact reference the bias goes.
TEST(LtvMpc, LongHorizonMsttr) { run_closed_loop<Msttr, 20>("msttr N=20", 0.1); }
TEST(LtvMpc, ConsistentOffsetsRemoveTheEulerBias) {
  run_closed_loop<Msttr, 5>("msttr consistent", 0.01, true);
  run_closed_loop<Ssttr, 5>("ssttr consistent", 0.01, true);
  run_closed_loop<Msttr, 20>("msttr N=20 consistent", 0.01, true);
}

TEST(LtvMpc, StatusesNeverThrow) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  LtvMpc<Msttr, 5> mpc(model);
  Msttr::State x = ref.state(0.0);
  EXPECT_EQ(mpc.step(0.0, x, ref).status, MpcStatus::kOk);
  const Msttr::Input planned_next = mpc.result().inputs.col(1);
  Msttr::State bad = x;
  bad[Msttr::kV] = std::nan("");
  const auto& r = mpc.step(0.2, bad, ref);
  EXPECT_EQ(r.status, MpcStatus::kInvalidState);
  EXPECT_EQ(r.u, planned_next);  // the previous plan, shifted
  EXPECT_EQ(mpc.step(std::nan(""), x, ref).status, MpcStatus::kInvalidArgument);
  // An articulation beyond ψmax cannot be brought back within one step: state bounds dropped.
  Msttr::State jack = ref.state(0.6);
  jack[Msttr::kPsi] = 0.95;
  const auto& rj = mpc.step(0.6, jack, ref);
  EXPECT_EQ(rj.status, MpcStatus::kStateBoundsRelaxed);
  EXPECT_EQ(rj.qp_status, QpStatus::kOptimal);
  EXPECT_TRUE((rj.u.cwiseAbs().array() <= model.input_max().array()).all());
}

TEST(LtvMpc, SettingsErrorsNameTheKey) {
  const Msttr model;
  auto error_of = [&](const std::function<void(LtvMpcSettings<Msttr>&)>& edit) {
    LtvMpcSettings<Msttr> s;
    edit(s);
    try {
      LtvMpc<Msttr, 5> mpc(model, s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of([](auto& s) { s.ts = 0.0; }).find("mpc.ts"), std::string::npos);
  EXPECT_NE(error_of([](auto& s) { s.r(1, 1) = 0.0; }).find("mpc.r"), std::string::npos);
  EXPECT_NE(error_of([](auto& s) { s.q(0, 0) = -1.0; }).find("mpc.q"), std::string::npos);
  EXPECT_NE(error_of([](auto& s) { s.p(0, 1) = 1.0; }).find("mpc.p"), std::string::npos);
  EXPECT_EQ(error_of([](auto&) {}), "");
}

}  // namespace
}  // namespace mcbf
