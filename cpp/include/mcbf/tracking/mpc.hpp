#pragma once
// LTV-MPC, the paper's nominal tracking controller, eq. (31):
//
//   min  |x_r,N − x_N|²_P + Σ_{k=0}^{N−1} |x_r,k − x_k|²_Q + |u_r,k − u_k|²_R
//   s.t. x_{k+1} = A_k x_k + B_k u_k + c_k   (the model linearised about (x_r,k, u_r,k), linearize.hpp)
//        x_0 = x(t) (measured, not constrained),  |x_k,i| <= x_max,i for k = 1..N (finite bounds only),
//        |u_k,i| <= u_max,i,  and for the SSTTR |δ1,k − δ1,k−1| <= ω1max·T_s with δ1,−1 the applied δ1.
//
// Condensing. With deviations δx_k = x_k − x_r,k, δu_k = u_k − u_r,k the dynamics read
//   δx_{k+1} = A_k δx_k + B_k δu_k + e_k,   e_k = x_r,k + F(x_r,k, u_r,k)·T_s − x_r,k+1,
// (e_k is the Euler step's mismatch with the exact reference; it is not zero and is kept, so this is
// exactly eq. (31)). Then δX = Γ δU + ξ with ξ the free response, and the decision is the stacked
// absolute input U = [u_0; …; u_{N−1}]:
//   minimise ½ Uᵀ H U + gᵀ U,   H = Γᵀ W̄ Γ + R̄,   g = Γᵀ W̄ ξ − H U_r
// (W̄ = blkdiag(Q, …, Q, P)); the QP objective is half of eq. (31) minus a constant. H is formed
// without any N·nx × N·nx product: with S_N = P, S_k = Q + A_kᵀ S_{k+1} A_k (a Riccati-like
// recursion without the inverse), block (i, j ≤ ... ) is H_ij = Γ_{j+1,i}ᵀ S_{j+1} B_j for i <= j;
// g by the adjoint recursion λ_N = P ξ_N, λ_k = Q ξ_k + A_kᵀ λ_{k+1}, g_δ,k = B_kᵀ λ_{k+1}.
// Cost O(N² nx² nu + N nx³), all in fixed-size Eigen storage.
//
// Rows of the QP: first the N−1 steering-rate rows (SSTTR), then the state bounds of steps 1..N,
// so that dropping the state bounds (the fallback) is num_rows = number of rate rows. The rate
// limit of the first input against the applied δ1 is folded into its box bounds.
//
// Failures are statuses (MpcStatus), never exceptions: when the QP with state bounds is
// infeasible the state bounds are dropped and the QP solved again (kStateBoundsRelaxed; the
// input bounds and rate limits still hold); when that fails too the controller replays the last
// optimal plan, shifted by one step per failed period (kFallbackPrevious), and after N failures
// the reference input (kFallbackReference), always clamped to the input bounds and rate limit.
// Warm start: the QP solver starts from the previous optimal active set (QpSettings::warm_start).
//
// The tractor heading of the measured state is unwrapped onto the branch of the reference's, so a
// heading measured in (−π, π] tracks a reference that has turned past π.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "mcbf/model/linearize.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/qp/solver.hpp"
#include "mcbf/tracking/reference.hpp"

namespace mcbf {

/// Outcome of an MPC step. kOk and kStateBoundsRelaxed come with an optimal plan; the others
/// with the documented fallback input.
enum class MpcStatus : int {
  kOk = 0,              ///< QP optimal with every constraint
  kStateBoundsRelaxed,  ///< QP infeasible with state bounds; optimal without them
  kFallbackPrevious,    ///< QP failed: the previous optimal plan, shifted, is replayed
  kFallbackReference,   ///< QP failed and no usable plan: the reference input, clamped
  kInvalidState,        ///< the measured state has a NaN or an infinity (fallback input returned)
  kInvalidArgument,     ///< t, the previous input or the reference is not finite (fallback input)
};

inline const char* to_string(MpcStatus s) {
  switch (s) {
    case MpcStatus::kOk: return "ok";
    case MpcStatus::kStateBoundsRelaxed: return "state_bounds_relaxed";
    case MpcStatus::kFallbackPrevious: return "fallback_previous";
    case MpcStatus::kFallbackReference: return "fallback_reference";
    case MpcStatus::kInvalidState: return "invalid_state";
    case MpcStatus::kInvalidArgument: return "invalid_argument";
  }
  return "unknown";
}

/// Per-model MPC facts: the paper's weights and which input (if any) has a rate limit.
template <class Model>
struct MpcModelTraits;

template <>
struct MpcModelTraits<Msttr> {
  static constexpr int kRateLimitedInput = -1;  ///< ω1 is an input of the MSTTR, bounded directly
  static double rate_max(const Msttr&) { return 0.0; }
  static Msttr::State q() { return (Msttr::State() << 1, 1, 0.5, 0, 0.05, 0.1, 0, 0).finished(); }
  static Msttr::Input r() { return Msttr::Input(0.01, 0.05, 0.05); }
};

template <>
struct MpcModelTraits<Ssttr> {
  static constexpr int kRateLimitedInput = Ssttr::kDelta1;  ///< |δ̇1| <= ω1max between periods
  static double rate_max(const Ssttr& m) { return m.params().limits.omega1_max; }
  static Ssttr::State q() { return (Ssttr::State() << 1, 1, 0.5, 0.5, 0.5).finished(); }
  static Ssttr::Input r() { return Ssttr::Input(0.01, 0.05); }
};

/// Settings of the LTV-MPC. Defaults are the paper's (N is the class's template argument).
template <class Model>
struct LtvMpcSettings {
  using StateMatrix = Eigen::Matrix<double, Model::kNx, Model::kNx>;
  using InputWeight = Eigen::Matrix<double, Model::kNu, Model::kNu>;
  double ts = 0.2;                                          ///< sampling time T_s [s]
  StateMatrix q = MpcModelTraits<Model>::q().asDiagonal();  ///< stage weight Q, symmetric PSD
  StateMatrix p = MpcModelTraits<Model>::q().asDiagonal();  ///< terminal weight P, symmetric PSD
  InputWeight r = MpcModelTraits<Model>::r().asDiagonal();  ///< input weight R, symmetric PD
  bool state_bounds = true;                                 ///< |x_k,i| <= state_max for k = 1..N
  /// false (the paper): c_k = (F − ∂F/∂x x_r − ∂F/∂u u_r)·T_s, so the Euler step from x_r,k misses
  /// x_r,k+1 by e_k and the MPC "corrects" that phantom error: a steady offset of order a·T_s²/2
  /// when braking and v²κ·T_s²/2 in a turn. true: c_k = x_r,k+1 − A_k x_r,k − B_k u_r,k, which
  /// makes the (exact) reference a solution of the discrete model and removes that bias.
  bool consistent_offsets = false;
  /// The reference's speed is the most the vehicle drives: with a finite cap, the state bound of v
  /// at step k is min(v_max, (1 + speed_cap)·max(v_r,k, speed_floor)) (with state_bounds; dropped with
  /// them when infeasible). Infinity: v_max only (the paper).
  double speed_cap = std::numeric_limits<double>::infinity();
  double speed_floor = 0.5;  ///< [m/s]: a reference at rest still lets the vehicle creep up to it
  QpSettings qp{};
};

/// What one MPC step returns.
template <class Model, int N>
struct LtvMpcResult {
  MpcStatus status = MpcStatus::kFallbackReference;
  QpStatus qp_status = QpStatus::kInvalidInput;
  int qp_iterations = 0;  ///< add/drop steps of the QP solves of this step (both, when relaxed)
  typename Model::Input u = Model::Input::Zero();  ///< u_nom: the input to apply now
  /// Predicted states x_0..x_N and inputs u_0..u_{N−1} of the linearised model (meaningful for
  /// kOk and kStateBoundsRelaxed; otherwise the fallback inputs and the reference states).
  Eigen::Matrix<double, Model::kNx, N + 1> states = Eigen::Matrix<double, Model::kNx, N + 1>::Zero();
  Eigen::Matrix<double, Model::kNu, N> inputs = Eigen::Matrix<double, Model::kNu, N>::Zero();
  /// The reference the step tracked: x_r at t + k T_s (k = 0..N), u_r (k = 0..N−1).
  Eigen::Matrix<double, Model::kNx, N + 1> reference_states = Eigen::Matrix<double, Model::kNx, N + 1>::Zero();
  Eigen::Matrix<double, Model::kNu, N> reference_inputs = Eigen::Matrix<double, Model::kNu, N>::Zero();
  double cost = 0.0;         ///< eq. (31) at the plan (k = 0 state term included)
  double duration_us = 0.0;  ///< wall time of the whole step (steady clock) [µs]
};

/// The LTV-MPC of eq. (31) for `Model` (Msttr or Ssttr) with horizon N. Construction validates the
/// settings (std::invalid_argument naming the key); step() does not allocate and never throws.
template <class Model, int N>
class LtvMpc {
 public:
  static constexpr int kNx = Model::kNx;
  static constexpr int kNu = Model::kNu;
  static constexpr int kHorizon = N;
  static constexpr int kNumVars = N * kNu;
  static constexpr int kMaxRows = N * kNx + N;
  static constexpr int kRateInput = MpcModelTraits<Model>::kRateLimitedInput;
  static_assert(N >= 1, "the horizon must be at least one step");

  using State = typename Model::State;
  using Input = typename Model::Input;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  using Settings = LtvMpcSettings<Model>;
  using Result = LtvMpcResult<Model, N>;
  using Problem = QpProblem<kNumVars, kMaxRows>;
  using Solver = QpSolver<kNumVars, kMaxRows>;
  using ReferenceStates = Eigen::Matrix<double, kNx, N + 1>;
  using ReferenceInputs = Eigen::Matrix<double, kNu, N>;

  explicit LtvMpc(const Model& model, const Settings& settings = {});

  /// One control period at time t from the measured state x: samples `reference` at t + k·T_s.
  /// u_prev: the input applied over the last period (used for the SSTTR's rate limit; nullptr at
  /// the first step, when no limit applies to the first input).
  const Result& step(double t, const State& x, const Reference<Model>& reference, const Input* u_prev = nullptr);

  /// The same with the reference given directly: x_r at t + k·T_s (k = 0..N) and u_r (k = 0..N−1),
  /// e.g. from another planner or a message.
  const Result& step(const State& x, const ReferenceStates& x_ref, const ReferenceInputs& u_ref,
                     const Input* u_prev = nullptr);

  /// Forget the previous plan and the QP's warm start (e.g. after a reset of the vehicle).
  void reset() {
    has_plan_ = false;
    solver_.reset_warm_start();
  }

  const Result& result() const { return result_; }
  /// The condensed QP of the last step (as last solved: after a relaxation, without state rows).
  const Problem& problem() const { return problem_; }
  /// Number of steering-rate rows (first rows of the QP) and of state-bound rows (after them).
  int num_rate_rows() const { return num_rate_rows_; }
  int num_state_rows() const { return num_state_rows_; }
  const Settings& settings() const { return settings_; }
  const Model& model() const { return model_; }
  /// The discrete LTV model of step k of the last horizon.
  const DiscreteLtv<Model>& ltv(int k) const { return ltv_[k]; }

 private:
  static Settings validated(const Settings& s) {
    auto bad = [](const std::string& key, const std::string& why) {
      throw std::invalid_argument(std::string("mpc.") + key + ": " + why);
    };
    if (!(std::isfinite(s.ts) && s.ts > 0.0)) bad("ts = " + std::to_string(s.ts), "expected a finite number > 0");
    auto check_psd = [&](const char* key, const auto& m, bool definite) {
      if (!m.allFinite()) bad(key, "expected finite entries");
      if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, m.cwiseAbs().maxCoeff()))
        bad(key, "expected a symmetric matrix");
      using M = std::decay_t<decltype(m)>;
      const Eigen::SelfAdjointEigenSolver<M> eig(m);
      const double lo = eig.eigenvalues().minCoeff();
      const double tol = 1e-12 * std::max(1.0, eig.eigenvalues().cwiseAbs().maxCoeff());
      if (definite ? !(lo > tol) : lo < -tol)
        bad(key, std::string("expected a positive ") + (definite ? "definite" : "semi-definite") +
                     " matrix (smallest eigenvalue " + std::to_string(lo) + ")");
    };
    check_psd("q", s.q, false);
    check_psd("p", s.p, false);
    check_psd("r", s.r, true);
    return s;
  }

  using Clock = std::chrono::steady_clock;

  static double elapsed_us(Clock::time_point start) {
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
  }

  /// Clamp an input to the box and (for the rate-limited input) to the rate limit around u_prev.
  Input clamp_input(Input u, const Input* u_prev) const {
    for (int i = 0; i < kNu; ++i) {
      double lo = -u_max_[i], hi = u_max_[i];
      if (i == kRateInput && u_prev) {
        const double prev = std::clamp((*u_prev)[i], -u_max_[i], u_max_[i]);
        lo = std::max(lo, prev - rate_step_);
        hi = std::min(hi, prev + rate_step_);
      }
      u[i] = std::clamp(u[i], lo, hi);
    }
    return u;
  }

  /// The input when no optimal plan exists this period: the last optimal plan shifted by the
  /// number of failed periods, or once it runs out the reference input; clamped either way.
  const Result& fallback(const Input* u_prev, Clock::time_point start) {
    ++plan_age_;
    const bool replay = has_plan_ && plan_age_ < N;
    result_.status = replay ? MpcStatus::kFallbackPrevious : MpcStatus::kFallbackReference;
    Input u = replay ? Input(plan_.col(plan_age_)) : Input(ur_.col(0));
    if (!u.allFinite()) u.setZero();
    result_.u = clamp_input(u, u_prev && u_prev->allFinite() ? u_prev : nullptr);
    for (int k = 0; k < N; ++k) {
      const int c = plan_age_ + k;
      result_.inputs.col(k) = (replay && c < N) ? Input(plan_.col(c)) : result_.u;
    }
    result_.inputs.col(0) = result_.u;
    result_.states = xr_;
    result_.reference_states = xr_;
    result_.reference_inputs = ur_;
    result_.cost = std::numeric_limits<double>::quiet_NaN();
    result_.duration_us = elapsed_us(start);
    return result_;
  }

  /// Invalid data: the fallback input, with the kind of failure as the status.
  const Result& finish_invalid(MpcStatus status, Clock::time_point start) {
    result_.qp_status = QpStatus::kInvalidInput;
    result_.qp_iterations = 0;
    if (!ur_.allFinite()) ur_.setZero();
    fallback(nullptr, start);
    result_.status = status;
    return result_;
  }

  const Result& solve(const State& x_measured, const Input* u_prev, Clock::time_point start) {
    if (!x_measured.allFinite()) return finish_invalid(MpcStatus::kInvalidState, start);
    if ((u_prev && !u_prev->allFinite()) || !xr_.allFinite() || !ur_.allFinite())
      return finish_invalid(MpcStatus::kInvalidArgument, start);
    const double ts = settings_.ts;
    State x0 = x_measured;
    x0[Model::kTheta] = xr_(Model::kTheta, 0) + std::remainder(x0[Model::kTheta] - xr_(Model::kTheta, 0), 2.0 * M_PI);

    // Linearise about the reference; residual e_k of the Euler step against the exact reference.
    for (int k = 0; k < N; ++k) {
      const State xr = xr_.col(k);
      const Input ur = ur_.col(k);
      ltv_[k] = linearize(model_, xr, ur, ts);
      if (settings_.consistent_offsets) {
        ltv_[k].c = xr_.col(k + 1) - ltv_[k].A * xr - ltv_[k].B * ur;
        e_[k].setZero();
      } else {
        e_[k] = ltv_[k].A * xr + ltv_[k].B * ur + ltv_[k].c - xr_.col(k + 1);
      }
    }
    if (!all_finite_ltv()) return finish_invalid(MpcStatus::kInvalidArgument, start);

    // Free response ξ_k (deviation from the reference with δU = 0) and Γ, block by block.
    xi_[0] = x0 - xr_.col(0);
    for (int k = 0; k < N; ++k) {
      xi_[k + 1] = ltv_[k].A * xi_[k] + e_[k];
      gamma_.template block<kNx, kNu>(k * kNx, k * kNu) = ltv_[k].B;
      for (int j = 0; j < k; ++j)
        gamma_.template block<kNx, kNu>(k * kNx, j * kNu).noalias() =
            ltv_[k].A * gamma_.template block<kNx, kNu>((k - 1) * kNx, j * kNu);
    }
    // Block row k of gamma_ is Γ_{k+1}: δx_{k+1} = Σ_j Γ_{k+1,j} δu_j + ξ_{k+1}.

    // Hessian by the backward recursion S_N = P, S_k = Q + A_kᵀ S_{k+1} A_k.
    Problem& qp = problem_;
    qp.num_vars = kNumVars;
    StateMatrix S = settings_.p;
    for (int j = N - 1; j >= 0; --j) {
      const InputMatrix SB = S * ltv_[j].B;
      for (int i = 0; i <= j; ++i) {
        const Eigen::Matrix<double, kNu, kNu> Hij = gamma_.template block<kNx, kNu>(j * kNx, i * kNu).transpose() * SB;
        qp.H.template block<kNu, kNu>(i * kNu, j * kNu) = Hij;
        qp.H.template block<kNu, kNu>(j * kNu, i * kNu) = Hij.transpose();
      }
      Eigen::Matrix<double, kNu, kNu> D = qp.H.template block<kNu, kNu>(j * kNu, j * kNu) + settings_.r;
      qp.H.template block<kNu, kNu>(j * kNu, j * kNu) = 0.5 * (D + D.transpose());
      if (j > 0) {
        // lazyProduct: an 8×8×8 product is past Eigen's small-size threshold and would go through
        // its blocked GEMM, whose set-up costs more than the product at this size.
        const StateMatrix SA = S.lazyProduct(ltv_[j].A);
        S.noalias() = ltv_[j].A.transpose().lazyProduct(SA);
        S += settings_.q;
      }
    }
    // Gradient by the adjoint recursion, then shifted from δU to U.
    State lambda = settings_.p * xi_[N];
    for (int k = N - 1; k >= 0; --k) {
      g_delta_.template segment<kNu>(k * kNu).noalias() = ltv_[k].B.transpose() * lambda;
      if (k > 0) lambda = settings_.q * xi_[k] + ltv_[k].A.transpose() * lambda;
    }
    for (int k = 0; k < N; ++k) u_ref_.template segment<kNu>(k * kNu) = ur_.col(k);
    qp.g.noalias() = g_delta_ - qp.H * u_ref_;

    // Input box; the first input's rate limit against the applied one is a tighter box.
    for (int k = 0; k < N; ++k) {
      qp.lb.template segment<kNu>(k * kNu) = -u_max_;
      qp.ub.template segment<kNu>(k * kNu) = u_max_;
    }
    if (kRateInput >= 0 && u_prev) {
      const double prev = std::clamp((*u_prev)[kRateInput], -u_max_[kRateInput], u_max_[kRateInput]);
      qp.lb[kRateInput] = std::max(qp.lb[kRateInput], prev - rate_step_);
      qp.ub[kRateInput] = std::min(qp.ub[kRateInput], prev + rate_step_);
    }
    // Rows: rate limits between consecutive inputs, then state bounds.
    int row = 0;
    if (kRateInput >= 0) {
      for (int k = 1; k < N; ++k, ++row) {
        qp.C.row(row).setZero();
        qp.C(row, k * kNu + kRateInput) = 1.0;
        qp.C(row, (k - 1) * kNu + kRateInput) = -1.0;
        qp.l[row] = -rate_step_;
        qp.u[row] = rate_step_;
      }
    }
    num_rate_rows_ = row;
    gamma_ur_.noalias() = gamma_ * u_ref_;
    if (settings_.state_bounds) {
      for (int k = 1; k <= N; ++k)
        for (int b = 0; b < num_bounded_; ++b, ++row) {
          const int i = bounded_[b];
          const int r = (k - 1) * kNx + i;
          qp.C.row(row) = gamma_.row(r);
          // x_k,i = Γ_row U + (x_r + ξ − Γ_row U_r).
          const double offset = xr_(i, k) + xi_[k][i] - gamma_ur_[r];
          double upper = x_max_[i];
          if (i == Model::kV && std::isfinite(settings_.speed_cap))
            upper = std::min(upper, (1.0 + settings_.speed_cap) * std::max(std::abs(xr_(i, k)), settings_.speed_floor));
          qp.l[row] = -x_max_[i] - offset;
          qp.u[row] = upper - offset;
        }
    }
    num_state_rows_ = row - num_rate_rows_;
    qp.num_rows = row;

    result_.reference_states = xr_;
    result_.reference_inputs = ur_;
    QpStatus st = solver_.solve(qp);
    int iterations = solver_.iterations();
    MpcStatus status = MpcStatus::kOk;
    if (st == QpStatus::kInfeasible && num_state_rows_ > 0) {
      qp.num_rows = num_rate_rows_;
      st = solver_.solve(qp);
      iterations += solver_.iterations();
      status = MpcStatus::kStateBoundsRelaxed;
    }
    result_.qp_status = st;
    result_.qp_iterations = iterations;
    if (st != QpStatus::kOptimal) return fallback(u_prev, start);

    // The plan and its predicted states; keep it for the fallback.
    const auto& z = solver_.solution();
    for (int k = 0; k < N; ++k) plan_.col(k) = z.template segment<kNu>(k * kNu);
    has_plan_ = true;
    plan_age_ = 0;
    delta_u_ = z - u_ref_;
    result_.states.col(0) = x0;
    double cost = (x0 - xr_.col(0)).dot(settings_.q * (x0 - xr_.col(0)));
    for (int k = 1; k <= N; ++k) {
      const State dx = gamma_.template middleRows<kNx>((k - 1) * kNx) * delta_u_ + xi_[k];
      result_.states.col(k) = xr_.col(k) + dx;
      cost += dx.dot((k == N ? settings_.p : settings_.q) * dx);
    }
    for (int k = 0; k < N; ++k) {
      const Input du = delta_u_.template segment<kNu>(k * kNu);
      cost += du.dot(settings_.r * du);
    }
    result_.inputs = plan_;
    // The QP meets the input bounds to its tolerance; the command meets them exactly.
    result_.u = clamp_input(plan_.col(0), nullptr);
    result_.cost = cost;
    result_.status = status;
    result_.duration_us = elapsed_us(start);
    return result_;
  }

  bool all_finite_ltv() const {
    for (int k = 0; k < N; ++k)
      if (!(ltv_[k].A.allFinite() && ltv_[k].B.allFinite() && e_[k].allFinite())) return false;
    return true;
  }

  Model model_;
  Settings settings_;
  Solver solver_;
  Problem problem_{};
  Result result_{};
  State x_max_;
  Input u_max_;
  double rate_step_ = 0.0;
  std::array<int, kNx> bounded_{};
  int num_bounded_ = 0;
  int num_rate_rows_ = 0, num_state_rows_ = 0;
  ReferenceStates xr_ = ReferenceStates::Zero();
  ReferenceInputs ur_ = ReferenceInputs::Zero();
  std::array<DiscreteLtv<Model>, N> ltv_{};
  std::array<State, N> e_{};
  std::array<State, N + 1> xi_{};
  Eigen::Matrix<double, N * kNx, kNumVars> gamma_;
  Eigen::Matrix<double, kNumVars, 1> g_delta_, u_ref_, delta_u_;
  Eigen::Matrix<double, N * kNx, 1> gamma_ur_;
  Eigen::Matrix<double, kNu, N> plan_ = Eigen::Matrix<double, kNu, N>::Zero();
  bool has_plan_ = false;
  int plan_age_ = 0;
};

template <class Model, int N>
LtvMpc<Model, N>::LtvMpc(const Model& model, const Settings& settings)
    : model_(model), settings_(validated(settings)), solver_(settings.qp) {
  x_max_ = model_.state_max();
  u_max_ = model_.input_max();
  rate_step_ = MpcModelTraits<Model>::rate_max(model_) * settings_.ts;
  num_bounded_ = 0;
  for (int i = 0; i < kNx; ++i)
    if (std::isfinite(x_max_[i])) bounded_[num_bounded_++] = i;
  gamma_.setZero();
}

template <class Model, int N>
auto LtvMpc<Model, N>::step(double t, const State& x, const Reference<Model>& reference, const Input* u_prev)
    -> const Result& {
  const auto start = std::chrono::steady_clock::now();
  if (!std::isfinite(t)) return finish_invalid(MpcStatus::kInvalidArgument, start);
  for (int k = 0; k <= N; ++k) {
    State xr;
    Input ur;
    reference.sample(t + k * settings_.ts, xr, ur);
    xr_.col(k) = xr;
    if (k < N) ur_.col(k) = ur;
  }
  return solve(x, u_prev, start);
}

template <class Model, int N>
auto LtvMpc<Model, N>::step(const State& x, const ReferenceStates& x_ref, const ReferenceInputs& u_ref,
                            const Input* u_prev) -> const Result& {
  const auto start = std::chrono::steady_clock::now();
  xr_ = x_ref;
  ur_ = u_ref;
  return solve(x, u_prev, start);
}

// Compiled once, in the library (cpp/src/instantiations_*.cpp), for both models at the default sizes:
// a translation unit that uses them compiles none of their work again.
extern template class LtvMpc<Msttr, 5>;
extern template class LtvMpc<Ssttr, 5>;

}  // namespace mcbf
