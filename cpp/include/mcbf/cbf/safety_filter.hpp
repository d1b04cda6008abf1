#pragma once
// The multi-CBF safety filter (paper Section III, QP (21)), for any input-affine model and any
// relative degree, with hard input bounds and a slack only when the hard problem is infeasible.
//
// One step:
//   1. the flow series of x(t) under ẋ = f(x) + G(x)·w is propagated once (barrier.hpp);
//   2. each configured body point's series is formed once; each obstacle adds one barrier per
//      point, h = |p − o|² − (ρ + r)² for a disc and h = φ(S) for a box, polygon or wall (S the
//      smooth lower bound of the distance to its core, φ its disc-like barrier: shape_barrier.hpp),
//      and each state limit two one-sided barriers;
//   3. each barrier of relative degree r gives the row  −L_g L_f^(r−1) h · w <= L_f^r h + Σ c_j h^(j)
//      (c from its gains, nested by default);
//   4. QP: min ½ (w − w_nom)ᵀ W (w − w_nom) s.t. the rows and |w| <= model.affine_input_max();
//      if infeasible, the same with one slack s >= 0 on every (unit-normalised) barrier row and
//      cost + ½ penalty·s², the input bounds staying hard;
//   5. with the backup check on (backup.hpp): the answer is applied only if the period it is held and
//      a brake-to-stop manoeuvre after it are verified safe; otherwise one blend of it with the committed
//      plan's next input, or that input itself (committed_plan.hpp: verified by induction), so no slack
//      is ever applied unverified and at most two trajectories are integrated per step;
//   6. u_safe = model.physical_input(w_safe), plus diagnostics.
// Work in the affine input w = model.affine_input(u) is exact for both models (identity for the
// MSTTR, [a, tanδ1] for the SSTTR). filter() allocates nothing, its work is bounded by the
// capacity (linear in the number of obstacles offered when over capacity), and every failure is a
// SafetyStatus. The constructor validates the configuration and throws std::invalid_argument
// naming the offending key and value.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/barrier.hpp"
#include "mcbf/cbf/committed_plan.hpp"
#include "mcbf/cbf/config.hpp"
#include "mcbf/cbf/gains.hpp"
#include "mcbf/cbf/result.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/qp/solver.hpp"

namespace mcbf {

/// Safety filter for `Model` with room for `MaxObstacles` obstacles, barriers of relative degree up
/// to `MaxDegree` (the order of the flow series) and up to `MaxPoints` body points.
template <class Model, int MaxObstacles, int MaxDegree = 3, int MaxPoints = kMaxBarrierPoints>
class SafetyFilter {
 public:
  static constexpr int kNx = Model::kNx;
  static constexpr int kNu = Model::kNu;
  static constexpr int kMaxObstacles = MaxObstacles;
  static constexpr int kMaxDegree = MaxDegree;
  static constexpr int kMaxPoints = MaxPoints;
  static constexpr int kMaxStateLimits = kNx;  ///< specs; each gives two one-sided barriers
  static constexpr int kMaxBarriers = MaxObstacles * MaxPoints + 2 * kMaxStateLimits;
  static_assert(MaxObstacles >= 1 && MaxDegree >= 1 && MaxPoints >= 1, "capacities must be positive");

  using State = typename Model::State;
  using Input = typename Model::Input;
  using Result = SafetyResult<kNu, kMaxBarriers, MaxDegree>;
  using Flow = FlowSeries<Model, MaxDegree>;
  using Series = typename Flow::Series;
  using Problem = QpProblem<kNu + 1, kMaxBarriers>;

  /// Validates the configuration against the model, finds (or verifies) each barrier's relative
  /// degree with the same AD at pseudo-random states, and prepares the QPs. Throws
  /// std::invalid_argument naming the key ("safety_filter.points[1].gains", ...) on bad values.
  SafetyFilter(const Model& model, const SafetyFilterConfig& config);

  const Model& model() const { return model_; }
  const SafetyFilterConfig& config() const { return config_; }
  int num_points() const { return num_points_; }
  int num_state_limits() const { return num_limits_; }
  /// Relative degree of config.points[i] / config.state_limits[i] (found by AD or verified).
  int point_degree(int i) const { return points_[i].chain.degree; }
  int state_limit_degree(int i) const { return limits_[i].chain.degree; }
  /// The limit actually used for config.state_limits[i].
  double state_limit_value(int i) const { return limits_[i].limit; }
  /// Every gain polynomial has real negative roots (else: see gain_warnings()).
  bool gains_theorem_backed() const { return theorem_backed_; }
  /// One message per barrier kind whose gains are outside Theorem 2 (empty when all are fine).
  const std::vector<std::string>& gain_warnings() const { return warnings_; }
  /// Forgets the QP warm start (e.g. after a jump in the scene).
  void reset() {
    hard_.reset_warm_start();
    relaxed_.reset_warm_start();
    last_u_.setZero();
    forget_plan();
  }
  /// Forgets the committed plan: the next step verifies from scratch.
  void forget_plan() {
    plans_[0].clear();
    plans_[1].clear();
    committed_ = applied_ = -1;
    blend_ = kStartBlend;
  }

  /// Stable name of a barrier: "tractor[0]:obstacle[3]" (the first point on the tractor against
  /// obstacle 3 of the caller's list), "psi_max:upper". Not for the control step (allocates).
  std::string barrier_name(const BarrierId& id) const {
    if (id.kind == BarrierKind::kObstacle)
      return point_name(id.spec) + ":obstacle[" + std::to_string(id.obstacle) + "]";
    return std::string(Model::state_name(limits_[id.spec].index)) + "_max:" + (id.upper ? "upper" : "lower");
  }
  /// Name of config.points[i] alone, e.g. "trailer[0]".
  std::string point_name(int i) const {
    return std::string(body_name(points_[i].body)) + "[" + std::to_string(points_[i].body_rank) + "]";
  }

  /// Evaluates every barrier (values, derivatives, level sets, rows) without solving the QP.
  /// The status covers the inputs only (state, obstacles, capacity, relative degree).
  SafetyStatus evaluate(const State& x, ObstacleView obstacles, Result& out);

  /// The safety filter step: the safe input closest to u_nom, and diagnostics. Allocation-free.
  /// `u_last` is the input applied over the period before (the backup manoeuvre holds the SSTTR's
  /// steering angle from it); nullptr: this filter's own last answer.
  SafetyStatus filter(const State& x, ObstacleView obstacles, const Input& u_nom, Result& out,
                      const Input* u_last = nullptr) {
    return step(x, obstacles, u_nom, out, u_last, true);
  }
  /// The same control step as the last filter() call again, with another nominal input (its answer
  /// replaces that call's: the committed plan is the one from before it).
  SafetyStatus refilter(const State& x, ObstacleView obstacles, const Input& u_nom, Result& out,
                        const Input* u_last = nullptr) {
    return step(x, obstacles, u_nom, out, u_last, false);
  }

  /// The backup check's verdict on applying u (physical) at x against the obstacles of the last
  /// evaluate() or filter() call, with the clearances of that step (diagnostics and tests; the
  /// filter itself calls it from filter()). Requires config.backup.enabled.
  BackupVerdict verify_backup(const State& x, const Input& u) { return backup_.verify(x, u); }
  /// ... with one manoeuvre only.
  BackupVerdict verify_backup(const State& x, const Input& u, BackupManoeuvre m) { return backup_.verify(x, u, m); }
  /// Whether the backup check is on.
  bool backup_enabled() const { return backup_on_; }

 private:
  using Barrier = typename Result::Barrier;
  using Plan = CommittedPlan<Model, MaxObstacles>;
  /// The blend's λ toward the answer: where it starts, and the range it is learnt in.
  static constexpr double kStartBlend = 0.5, kMinBlend = 1.0 / 64.0, kMaxBlend = 0.875;

  SafetyStatus step(const State& x, ObstacleView obstacles, const Input& u_nom, Result& out, const Input* u_last,
                    bool new_step);

  /// Gains in fixed storage: row coefficients c_0..c_(r−1) and the level-set expansions.
  struct Chain {
    int degree = 0;
    double coeff[MaxDegree] = {};
    double level[MaxDegree][MaxDegree] = {};  ///< m^j = Σ_{i<=j} level[j][i] h^(i)
    bool levels_defined = false;
  };
  struct PointData {
    Body body = Body::kTractor;
    int body_rank = 0;  ///< index among the points on the same body (for names)
    double offset = 0.0;
    double clearance = 0.0;
    double speed_weight = 0.0;   ///< γ of h − γ v²
    double static_margin = 0.0;  ///< uncertainty.hpp: static_point_margin
    double speed_factor = 1.0;   ///< uncertainty.hpp: point_speed_factor
    Chain chain;
  };
  struct LimitData {
    int index = 0;
    double limit = 0.0;
    Chain chain;
  };

  static SafetyStatus worst(SafetyStatus a, SafetyStatus b) { return severity(a) >= severity(b) ? a : b; }

  static void reset_flags(Result& out) {
    out.num_barriers = 0;
    out.relaxed = false;
    out.obstacles_relaxed = false;
    out.slack = 0.0;
    out.qp_iterations = 0;
    out.num_active_rows = 0;
    out.num_rows_dropped = 0;
    out.backup = BackupOutcome::kOff;
    out.backup_blend = 1.0;
    out.backup_checks = 0;
    out.backup_plan_age = 0;
    out.backup_rejected = BackupVerdict{};
    out.backup_time = 0.0;
    out.qp_status = QpStatus::kInvalidInput;
    out.qp_time = 0.0;
    for (int i = 0; i < kNu; ++i) out.bound_side[i] = QpSide::kInactive;
    out.inside_safety_distance = false;
    out.authority_lost = false;
    out.in_level_sets = true;
    out.degree_ok = true;
    out.nominal_invalid = false;
    out.num_obstacles_used = 0;
    out.num_obstacles_ignored = 0;
    out.num_obstacles_invalid = 0;
  }

  // ---------------------------------------------------------------- configuration
  /// Refuses points that leave part of a protected body's box (grown by the declared footprint
  /// uncertainty) outside every disc of that body's points: the barriers would hold while it touched.
  void check_coverage(const std::string& key) const {
    const double grow = config_.uncertainty.footprint;
    if (!(std::isfinite(grow) && grow >= 0))
      throw std::invalid_argument(key + ".uncertainty.footprint = " + std::to_string(grow) +
                                  ": expected a finite number >= 0");
    for (int b = 0; b < kNumBodies; ++b) {
      if (!config_.protected_bodies[b]) continue;
      const Body body = static_cast<Body>(b);
      const std::vector<AxisDisc> discs = body_discs(config_.points, body);
      const std::string name =
          std::string("the ") + body_name(body) + "'s box" + (grow > 0 ? " (grown by uncertainty.footprint)" : "");
      if (const auto why = coverage_gap(name, grown_footprint(model_.footprint(body), grow), body, discs))
        throw std::invalid_argument(key + ".points: " + *why +
                                    ". Add points or raise their clearance (default_config(model) covers the "
                                    "model's boxes), or set protected_bodies[" +
                                    std::to_string(b) + "] = false if nothing is to keep the " + body_name(body) +
                                    " clear");
    }
  }

  void configure() {
    const std::string key = "safety_filter";
    if (config_.points.size() > static_cast<std::size_t>(MaxPoints))
      throw std::invalid_argument(key + ".points: " + std::to_string(config_.points.size()) +
                                  " points given, this filter holds at most " + std::to_string(MaxPoints));
    if (config_.state_limits.size() > static_cast<std::size_t>(kMaxStateLimits))
      throw std::invalid_argument(key + ".state_limits: " + std::to_string(config_.state_limits.size()) +
                                  " limits given, at most " + std::to_string(kMaxStateLimits));
    auto positive = [&](const std::string& k, double v) {
      if (!(std::isfinite(v) && v > 0))
        throw std::invalid_argument(k + " = " + std::to_string(v) + ": expected a finite number > 0");
    };
    positive(key + ".slack_penalty", config_.slack_penalty);
    if (!(std::isfinite(config_.authority_threshold) && config_.authority_threshold >= 0))
      throw std::invalid_argument(key + ".authority_threshold = " + std::to_string(config_.authority_threshold) +
                                  ": expected a finite number >= 0");
    positive(key + ".degree_tolerance", config_.degree_tolerance);
    if (!config_.weights.empty() && config_.weights.size() != static_cast<std::size_t>(kNu))
      throw std::invalid_argument(key + ".weights: " + std::to_string(config_.weights.size()) +
                                  " weights given, expected " + std::to_string(kNu) + " (one per input)");
    for (int i = 0; i < kNu; ++i) {
      weights_[i] = config_.weights.empty() ? 1.0 : config_.weights[i];
      positive(key + ".weights[" + std::to_string(i) + "]", weights_[i]);
    }
    w_max_ = model_.affine_input_max();
    {
      const DeclaredUncertainty& u = config_.uncertainty;
      const std::pair<const char*, double> values[] = {{"l1_low", u.l1_low},
                                                       {"l1_high", u.l1_high},
                                                       {"l2_low", u.l2_low},
                                                       {"l2_high", u.l2_high},
                                                       {"position", u.position},
                                                       {"heading", u.heading},
                                                       {"articulation", u.articulation},
                                                       {"speed", u.speed},
                                                       {"obstacle_position", u.obstacle_position},
                                                       {"obstacle_radius", u.obstacle_radius},
                                                       {"delay", u.delay},
                                                       {"measurement_delay", u.measurement_delay}};
      for (const auto& [name, v] : values)
        if (!(std::isfinite(v) && v >= 0))
          throw std::invalid_argument(key + ".uncertainty." + name + " = " + std::to_string(v) +
                                      ": expected a finite number >= 0");
      if (u.l1_low > u.l1_high || u.l2_low > u.l2_high)
        throw std::invalid_argument(key + ".uncertainty: a wheelbase interval has low > high");
      uncertain_ = u.any();
    }

    int rank[kNumBodies] = {0, 0};
    num_points_ = static_cast<int>(config_.points.size());
    for (int p = 0; p < num_points_; ++p) {
      const PointBarrierSpec& s = config_.points[p];
      const std::string k = key + ".points[" + std::to_string(p) + "]";
      if (s.body != Body::kTractor && s.body != Body::kTrailer)
        throw std::invalid_argument(k + ".body = " + std::to_string(static_cast<int>(s.body)) + ": unknown body");
      if (!std::isfinite(s.offset))
        throw std::invalid_argument(k + ".offset = " + std::to_string(s.offset) + ": expected a finite number");
      if (!(std::isfinite(s.clearance) && s.clearance >= 0))
        throw std::invalid_argument(k + ".clearance = " + std::to_string(s.clearance) +
                                    ": expected a finite number >= 0");
      if (!(std::isfinite(s.speed_weight) && s.speed_weight >= 0))
        throw std::invalid_argument(k + ".speed_weight = " + std::to_string(s.speed_weight) +
                                    ": expected a finite number >= 0");
      PointData& d = points_[p];
      d.body = s.body;
      d.body_rank = rank[static_cast<int>(s.body)]++;
      d.offset = s.offset;
      d.clearance = s.clearance;
      d.speed_weight = s.speed_weight;
      d.static_margin = static_point_margin(model_.params().l2, s.body, s.offset, config_.uncertainty);
      d.speed_factor = point_speed_factor(model_, s.body, s.offset, config_.uncertainty);
      const int found = probe_degree([&](const typename Flow::State& xs, const Obstacle& o) {
        Series h = obstacle_barrier(model_.template body_point<Series>(xs, s.body, s.offset), o, s.clearance);
        if (s.speed_weight > 0.0) h -= speed_term<Model>(xs, s.speed_weight);
        return h;
      });
      d.chain = make_chain(k + " (" + point_name(p) + ")", s.gains, s.declared_degree, found);
    }
    check_coverage(key);

    num_limits_ = static_cast<int>(config_.state_limits.size());
    const State smax = model_.state_max();
    for (int i = 0; i < num_limits_; ++i) {
      const StateLimitSpec& s = config_.state_limits[i];
      const std::string k = key + ".state_limits[" + std::to_string(i) + "]";
      if (s.index < 0 || s.index >= kNx)
        throw std::invalid_argument(k + ".index = " + std::to_string(s.index) + ": expected a state index in [0, " +
                                    std::to_string(kNx) + ")");
      LimitData& d = limits_[i];
      d.index = s.index;
      d.limit = std::isnan(s.limit) ? smax[s.index] : s.limit;
      positive(k + ".limit (" + Model::state_name(s.index) + ")", d.limit);
      const int index = s.index;
      const int found = probe_degree(
          [&](const typename Flow::State& xs, const Obstacle&) { return state_limit_barrier(xs[index], 1.0, true); });
      d.chain = make_chain(k + " (" + Model::state_name(s.index) + "_max)", s.gains, s.declared_degree, found);
    }

    configure_backup(key + ".backup");

    // The QPs' Hessians are constant: factorise once. Hard: W; relaxed: diag(W, penalty).
    hard_problem_.num_vars = kNu;
    relaxed_problem_.num_vars = kNu + 1;
    hard_problem_.H.setZero();
    relaxed_problem_.H.setZero();
    for (int i = 0; i < kNu; ++i) {
      hard_problem_.H(i, i) = weights_[i];
      relaxed_problem_.H(i, i) = weights_[i];
      hard_problem_.lb[i] = relaxed_problem_.lb[i] = -w_max_[i];
      hard_problem_.ub[i] = relaxed_problem_.ub[i] = w_max_[i];
    }
    relaxed_problem_.H(kNu, kNu) = config_.slack_penalty;
    relaxed_problem_.lb[kNu] = 0.0;
    relaxed_problem_.ub[kNu] = std::numeric_limits<double>::infinity();
    relaxed_problem_.g[kNu] = 0.0;
    if (!hard_factor_.compute(hard_problem_.H, kNu) || !relaxed_factor_.compute(relaxed_problem_.H, kNu + 1))
      throw std::invalid_argument(key + ": the QP Hessian (weights, slack_penalty) is not positive definite");
  }

  void configure_backup(const std::string& key) {
    const BackupSettings& b = config_.backup;
    backup_on_ = b.enabled;
    if (!b.enabled) return;
    auto positive = [&](const char* name, double v) {
      if (!(std::isfinite(v) && v > 0))
        throw std::invalid_argument(key + "." + name + " = " + std::to_string(v) + ": expected a finite number > 0");
    };
    positive("period", b.period);
    positive("substep", b.substep);
    positive("horizon", b.horizon);
    positive("stop_speed", b.stop_speed);
    if (b.substep > b.period * (1.0 + 1e-9))
      throw std::invalid_argument(key + ".substep = " + std::to_string(b.substep) + ": longer than the period " +
                                  std::to_string(b.period) + " s");
    if (b.horizon < b.period)
      throw std::invalid_argument(key + ".horizon = " + std::to_string(b.horizon) + ": shorter than the period " +
                                  std::to_string(b.period) + " s");
    if (b.horizon / b.substep > 1e6)
      throw std::invalid_argument(key + ".horizon = " + std::to_string(b.horizon) + ": more than 10^6 sub-steps of " +
                                  std::to_string(b.substep) + " s");
    backup_.configure(model_, b);
    backup_.set_speed_error(config_.uncertainty.speed);
    for (int p = 0; p < num_points_; ++p) backup_.add_point(points_[p].body, points_[p].offset);
    // Every limit the model has, and every limit the configuration adds, along the whole trajectory.
    const State smax = model_.state_max();
    for (int i = 0; i < kNx; ++i)
      if (std::isfinite(smax[i])) backup_.add_limit(i, smax[i]);
    for (int i = 0; i < num_limits_; ++i) backup_.add_limit(limits_[i].index, limits_[i].limit);
  }

  /// The backup check on the QP's answer in out.w_safe (status `qp`: kOk or kRelaxed), with the committed
  /// plan (committed_plan.hpp): at most two trajectories are integrated.
  ///   - The answer, with the plan's manoeuvre. Verified: applied, and it is the plan from now on.
  ///   - Otherwise, while the plan still describes the world: one candidate more, in turn a blend of the
  ///     answer with the plan's next input (its λ learnt over the steps: doubled after a verified blend,
  ///     halved after a rejected one), the answer with the other manoeuvre, and the answer's steering
  ///     with the plan's braking. Verified: it is the plan; not: the plan's next input is applied
  ///     (kCommitted), verified by induction.
  ///   - When no plan describes the world (none yet, the estimate or the obstacles off it): the
  ///     manoeuvre's input from here. Not verified: the step is kRelaxed, and the other manoeuvre is tried
  ///     first at the next.
  /// `new_step`: a control period has passed since the last call (false when the same step is filtered
  /// again with another nominal: the plan of the call before is not the one applied).
  SafetyStatus shield(const State& x, const Input& u_last, SafetyStatus qp, Result& out, bool new_step) {
    const auto t0 = std::chrono::steady_clock::now();
    if (new_step) {
      committed_ = applied_;
      if (committed_ >= 0) plans_[committed_].advance();
    }
    applied_ = -1;
    const double period = config_.backup.period, speed_error = config_.uncertainty.speed;
    Plan* plan = committed_ >= 0 ? &plans_[committed_] : nullptr;
    const bool trusted =
        plan != nullptr && plan->holds(model_, x, used_obstacles_, used_, num_used_, config_.uncertainty, period);
    const BackupManoeuvre m = trusted ? plan->manoeuvre() : backup_.preferred();
    const int fresh = committed_ == 0 ? 1 : 0;  // the slot the plan verified at this step goes to
    const auto verify = [&](const Input& w, BackupManoeuvre mm) {
      ++out.backup_checks;
      return backup_.verify(x, model_.physical_input(w), mm, plans_[fresh].record(), Plan::kCapacity);
    };
    const auto commit = [&](const BackupVerdict& v) {
      plans_[fresh].commit(v.periods + 1, v.safe(), v.manoeuvre, used_obstacles_, used_, num_used_);
      applied_ = fresh;
      backup_.prefer(v.manoeuvre);
    };
    const Input w_answer = out.w_safe;
    BackupManoeuvre unverified_stop = m;  // the manoeuvre whose input is applied when nothing verifies
    out.backup_checks = 0;
    out.backup_plan_age = 0;
    SafetyStatus status = qp;
    const BackupVerdict answer = verify(w_answer, m);
    if (answer.safe()) {
      commit(answer);
      out.backup = BackupOutcome::kAnswer;
      if (qp != SafetyStatus::kOk) status = SafetyStatus::kBackup;  // the relaxed QP's answer, verified
    } else {
      out.backup_rejected = answer;
      Input w_next = model_.affine_input(backup_input(model_, x, u_last, m, period, speed_error));
      const bool next_ok = project_into_bounds(w_next);
      if (!next_ok) w_next = Input::Zero();
      out.w_safe = w_next;
      out.backup_blend = 0.0;
      if (trusted && next_ok) {
        status = SafetyStatus::kBackup;
        // The second candidate, in turn: the blend; the answer with the other manoeuvre; the answer's
        // steering with the plan's braking (brake, and steer as the QP asked).
        const int kind = second_candidate_;
        second_candidate_ = (second_candidate_ + 1) % 3;
        Input w = w_next + blend_ * (w_answer - w_next);
        if (kind == 1) w = w_answer;
        if (kind == 2) {
          w = w_answer;
          w[Model::kLongitudinalInput] = w_next[Model::kLongitudinalInput];
        }
        const BackupVerdict v = verify(w, kind == 1 ? other_manoeuvre(m) : m);
        if (v.safe()) {
          commit(v);
          out.w_safe = w;
          out.backup_blend = kind == 0 ? blend_ : 1.0;
          out.backup = kind == 1 ? BackupOutcome::kAnswer : BackupOutcome::kBlend;
          if (kind == 1 && qp == SafetyStatus::kOk) status = SafetyStatus::kOk;  // the hard QP's own answer
          if (kind == 0) blend_ = std::min(kMaxBlend, 2.0 * blend_);
        } else {
          applied_ = committed_;
          out.backup = BackupOutcome::kCommitted;
          out.backup_plan_age = plan->age();
          if (kind == 0) blend_ = std::max(kMinBlend, 0.5 * blend_);
        }
      } else {
        // No plan to fall back on. An answer that broke a state limit was most likely folded by the
        // manoeuvre's steering (a held turn past ψ_max), not by its own input: the other manoeuvre's
        // input is then the one checked, within the same two trajectories.
        const BackupManoeuvre mm = answer.violation == BackupViolation::kStateLimit ? other_manoeuvre(m) : m;
        bool mm_ok = next_ok;
        if (mm != m) {
          w_next = model_.affine_input(backup_input(model_, x, u_last, mm, period, speed_error));
          mm_ok = project_into_bounds(w_next);
          if (!mm_ok) w_next = Input::Zero();
          out.w_safe = w_next;
        }
        unverified_stop = mm;
        const BackupVerdict v = mm_ok ? verify(w_next, mm) : BackupVerdict{BackupViolation::kNonFinite};
        if (v.safe()) {
          commit(v);
          out.backup = BackupOutcome::kManoeuvre;
          status = SafetyStatus::kBackup;
        } else {
          out.backup = BackupOutcome::kUnverified;
          status = SafetyStatus::kRelaxed;
          backup_.prefer(other_manoeuvre(mm));
        }
      }
      out.relaxed = status == SafetyStatus::kRelaxed;
    }
    out.backup_manoeuvre = applied_ >= 0 ? plans_[applied_].manoeuvre() : unverified_stop;
    if (status != qp) {  // the applied input changed: margins and activity at it
      for (int i = 0; i < out.num_barriers; ++i) {
        Barrier& bd = out.barriers[i];
        bd.margin = bd.b - bd.a.dot(out.w_safe);
        bd.m[bd.degree] = bd.margin;
      }
    }
    out.backup_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return status;
  }

  template <class H>
  int probe_degree(H&& h) const {
    return probe_relative_degree<MaxDegree>(model_, std::forward<H>(h));
  }

  Chain make_chain(const std::string& where, const Gains& gains, int declared, int found) {
    if (found == 0)
      throw std::invalid_argument(where + ": the barrier depends on the input directly (relative degree 0)");
    if (found < 0)
      throw std::invalid_argument(where + ": no input appears in the first " + std::to_string(MaxDegree) +
                                  " derivatives (relative degree > " + std::to_string(MaxDegree) +
                                  ", the filter's MaxDegree, or the barrier is uncontrollable)");
    if (declared != 0 && declared != found)
      throw std::invalid_argument(where + ".declared_degree = " + std::to_string(declared) +
                                  ": the AD finds the input first at order " + std::to_string(found));
    if (gains.degree() != found)
      throw std::invalid_argument(where + ".gains: " + std::to_string(gains.degree()) + " gains given (" +
                                  gains.describe() + ") for relative degree " + std::to_string(found) +
                                  ": expected one gain per level");
    Chain c;
    c.degree = found;
    const std::vector<double> coeff = gains.coefficients();
    for (int j = 0; j < found; ++j) c.coeff[j] = coeff[j];
    const auto levels = gains.level_coefficients();
    c.levels_defined = !levels.empty();
    for (std::size_t j = 0; j < levels.size(); ++j)
      for (std::size_t i = 0; i < levels[j].size(); ++i) c.level[j][i] = levels[j][i];
    if (!gains.theorem_backed()) {
      theorem_backed_ = false;
      warnings_.push_back(where + ": gains " + gains.describe() +
                          ". The coefficient form is not a nested class-K chain; prefer nested gains.");
    }
    return c;
  }

  // ---------------------------------------------------------------- the step
  /// Fills used_ with the obstacles to filter against: the valid ones, and when there are more
  /// than the capacity, the MaxObstacles with the least clearance to any configured point.
  SafetyStatus select_obstacles(const State& x, ObstacleView obstacles, Result& out) {
    SafetyStatus status = SafetyStatus::kOk;
    num_used_ = 0;
    const int n = obstacles.data ? std::max(obstacles.count, 0) : 0;
    int num_valid = 0;
    for (int k = 0; k < n; ++k) {
      if (!obstacles[k].is_valid()) {
        ++out.num_obstacles_invalid;
        continue;
      }
      ++num_valid;
    }
    if (out.num_obstacles_invalid > 0) status = SafetyStatus::kInvalidObstacle;
    if (num_valid <= MaxObstacles) {
      for (int k = 0; k < n; ++k)
        if (obstacles[k].is_valid()) used_[num_used_++] = k;
    } else {
      status = worst(status, SafetyStatus::kTooManyObstacles);
      Point2<double> pts[MaxPoints];
      for (int p = 0; p < num_points_; ++p)
        pts[p] = model_.template body_point<double>(x, points_[p].body, points_[p].offset);
      double key[MaxObstacles];
      for (int k = 0; k < n; ++k) {
        const Obstacle& o = obstacles[k];
        if (!o.is_valid()) continue;
        double c = std::numeric_limits<double>::infinity();
        for (int p = 0; p < num_points_; ++p) {
          const double d =
              o.is_disc() ? std::hypot(pts[p].x - o.x, pts[p].y - o.y) - o.radius : signed_distance(o, pts[p]);
          c = std::fmin(c, d - points_[p].clearance);
        }
        // Insertion into the sorted (by clearance) list of the best MaxObstacles so far.
        if (num_used_ == MaxObstacles && !(c < key[num_used_ - 1])) continue;
        int pos = num_used_ < MaxObstacles ? num_used_++ : MaxObstacles - 1;
        while (pos > 0 && key[pos - 1] > c) {
          key[pos] = key[pos - 1];
          used_[pos] = used_[pos - 1];
          --pos;
        }
        key[pos] = c;
        used_[pos] = k;
      }
      std::sort(used_, used_ + num_used_);  // rows in the caller's order, whatever the clearance
      out.num_obstacles_ignored = num_valid - num_used_;
    }
    out.num_obstacles_used = num_used_;
    // The planes live in the obstacle's own frame: they change only with its core (rarely), not with
    // its pose, so they are kept from the last step when the core is the same.
    for (int k = 0; k < num_used_; ++k) {
      const Obstacle& o = obstacles[used_[k]];
      if (o.is_disc()) continue;
      Obstacle& core = planes_core_[k];
      bool same = core.num_vertices == o.num_vertices && planes_[k].count > 0;
      for (int i = 0; same && i < o.num_vertices; ++i)
        same = core.vertices[i].x == o.vertices[i].x && core.vertices[i].y == o.vertices[i].y;
      if (same) continue;
      planes_[k] = SupportPlanes(o);
      core.num_vertices = o.num_vertices;
      core.vertices = o.vertices;
    }
    return status;
  }

  void fill(const Series& hs, const Chain& chain, Barrier& bd) const {
    const int r = chain.degree;
    const BarrierDerivatives<kNu, MaxDegree> d = barrier_derivatives<MaxDegree>(hs, r);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    bd.degree = r;
    bd.h = d.h[0];
    for (int j = 0; j <= MaxDegree; ++j) bd.derivatives[j] = j <= r ? d.h[j] : nan;
    double b = d.h[r];
    for (int j = 0; j < r; ++j) b += chain.coeff[j] * d.h[j];
    bd.a = -d.lg_lf;
    bd.b = b;
    bd.authority = d.lg_lf.norm();
    bd.authority_lost = bd.authority < config_.authority_threshold;
    bd.degree_ok = d.leak <= config_.degree_tolerance * (1.0 + d.lg_lf.template lpNorm<Eigen::Infinity>());
    bd.inside = bd.h < 0.0;
    bool in = chain.levels_defined;
    for (int j = 0; j <= MaxDegree; ++j) bd.m[j] = nan;
    if (chain.levels_defined) {
      for (int j = 0; j < r; ++j) {
        double m = 0.0;
        for (int i = 0; i <= j; ++i) m += chain.level[j][i] * d.h[i];
        bd.m[j] = m;
        in = in && m >= 0.0;
      }
    }
    bd.in_level_sets = in;
    bd.margin = b;
    bd.multiplier = 0.0;
    bd.active = false;
  }

  /// Writes barrier row a·w <= b as row `r` of `problem`'s input columns, scaled by `inv` (1/|a|),
  /// with its right side clamped to [−reach − 1, reach + 1] (see solve()) and no lower side.
  template <class Problem>
  void write_row(const Barrier& bd, double inv, int r, Problem& problem) const {
    double reach = 0.0;
    for (int l = 0; l < kNu; ++l) {
      problem.C(r, l) = bd.a[l] * inv;
      reach += std::abs(problem.C(r, l)) * w_max_[l];
    }
    problem.u[r] = std::clamp(bd.b * inv, -reach - 1.0, reach + 1.0);
    problem.l[r] = -std::numeric_limits<double>::infinity();
  }

  /// Solves the hard QP, and the relaxed one if the hard one is infeasible.
  SafetyStatus solve(Result& out) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nb = out.num_barriers;
    // Rows normalised to unit norm: the same feasible set, a scale-free slack, and rows of h in
    // m² next to rows of ψ in rad stay comparable for the solver. A zero row is dropped when it
    // holds (0 <= b) and makes the hard problem infeasible when it does not.
    // The normalised right side is then clamped to [−reach − 1, reach + 1], reach = Σ|â_l| w_max,l
    // (the most â·w can be within the input bounds). That leaves the hard problem as it was (beyond
    // +reach a row holds for every bounded w, below −reach it holds for none), and keeps a row with
    // almost no authority (â from |a| ≈ 1e-80, b̂ ≈ −1e80: a state past its limit at v ≈ 0) from
    // handing the relaxed problem a slack so large that the solver's tolerances lose the bounds.
    // A row that every input within the bounds satisfies (b >= Σ|a_l| w_max,l: a far obstacle, a
    // state far from its limit) can never be active: it is left out of the QP, exactly.
    int nr = 0;
    int dropped = 0;
    bool zero_row_violated = false;
    for (int i = 0; i < nb; ++i) {
      const Barrier& bd = out.barriers[i];
      const double n = bd.a.norm();
      row_scale_[i] = n;
      if (always_holds(bd)) {
        row_of_[i] = -1;
        ++dropped;
        continue;
      }
      if (n == 0.0) {
        row_of_[i] = -1;
        zero_row_violated = true;
        continue;
      }
      row_of_[i] = nr;
      barrier_of_[nr] = i;
      write_row(bd, 1.0 / n, nr, hard_problem_);
      ++nr;
    }
    hard_problem_.num_rows = nr;
    out.num_rows_dropped = dropped;
    for (int l = 0; l < kNu; ++l) hard_problem_.g[l] = -weights_[l] * out.w_nom[l];

    SafetyStatus status = SafetyStatus::kOk;
    QpStatus qs = QpStatus::kInfeasible;
    if (!zero_row_violated) {
      qs = hard_.solve(hard_problem_, hard_factor_);
      out.qp_iterations += hard_.iterations();
    }
    const QpSolver<kNu + 1, kMaxBarriers>* used = &hard_;
    if (qs == QpStatus::kOptimal) {
      out.w_safe = hard_.solution().template head<kNu>();
    } else {
      // Relaxed, in two tiers. First the obstacle rows stay hard and the state limits (|δ|, |ψ|,
      // |v|, |a|) share one slack s >= 0: a limit overshot by s is a recoverable excursion, a
      // collision is not. If even that is infeasible, every row gets the slack (always feasible).
      // The input bounds stay hard throughout.
      int rr = 0;
      for (int i = 0; i < nb; ++i) {
        const Barrier& bd = out.barriers[i];
        const double n = row_scale_[i];
        if (always_holds(bd)) continue;
        write_row(bd, n == 0.0 ? 1.0 : 1.0 / n, rr, relaxed_problem_);
        relaxed_problem_.C(rr, kNu) = bd.id.kind == BarrierKind::kStateLimit ? -1.0 : 0.0;  // the slack
        row_of_[i] = rr;
        barrier_of_[rr] = i;
        ++rr;
      }
      relaxed_problem_.num_rows = rr;
      for (int l = 0; l < kNu; ++l) relaxed_problem_.g[l] = -weights_[l] * out.w_nom[l];
      qs = relaxed_.solve(relaxed_problem_, relaxed_factor_);
      out.qp_iterations += relaxed_.iterations();
      if (qs != QpStatus::kOptimal) {  // the second tier: the slack on the obstacle rows too
        for (int r = 0; r < rr; ++r) relaxed_problem_.C(r, kNu) = -1.0;
        qs = relaxed_.solve(relaxed_problem_, relaxed_factor_);
        out.qp_iterations += relaxed_.iterations();
        out.obstacles_relaxed = true;
      }
      used = &relaxed_;
      if (qs == QpStatus::kOptimal) {
        out.w_safe = relaxed_.solution().template head<kNu>();
        out.slack = relaxed_.solution()[kNu];
        out.relaxed = true;
        status = SafetyStatus::kRelaxed;
      } else {
        status = SafetyStatus::kQpFailure;
      }
    }
    // The solver meets the bounds to its tolerance (seen: 2e-9 past them after a relaxed solve); the
    // command must meet them exactly, so a solution within 1e-6 (relative) is projected onto them.
    // Further out, or not finite, it is a numerical failure, not an answer.
    if (status != SafetyStatus::kQpFailure && !project_into_bounds(out.w_safe)) {
      qs = QpStatus::kNumericalFailure;
      status = SafetyStatus::kQpFailure;
    }
    out.qp_status = qs;
    out.qp_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (status == SafetyStatus::kQpFailure) return status;

    int active = 0;
    for (int i = 0; i < nb; ++i) {
      Barrier& bd = out.barriers[i];
      bd.margin = bd.b - bd.a.dot(out.w_safe);
      bd.m[bd.degree] = bd.margin;
      const int row = row_of_[i];
      if (row >= 0 && used->row_side(row) != QpSide::kInactive) {
        bd.active = true;
        const double n = row_scale_[i] == 0.0 ? 1.0 : row_scale_[i];
        bd.multiplier = used->row_multipliers()[row] / n;
        ++active;
      }
    }
    out.num_active_rows = active;
    for (int l = 0; l < kNu; ++l) out.bound_side[l] = used->bound_side(l);
    return status;
  }

  /// The row a·w <= b holds for every w within the input bounds.
  bool always_holds(const Barrier& bd) const {
    double reach = 0.0;
    for (int l = 0; l < kNu; ++l) reach += std::abs(bd.a[l]) * w_max_[l];
    return bd.b >= reach;
  }

  bool project_into_bounds(Input& w) const {
    for (int l = 0; l < kNu; ++l) {
      if (!(std::abs(w[l]) <= w_max_[l] * (1.0 + 1e-6))) return false;  // also false for NaN
      w[l] = std::clamp(w[l], -w_max_[l], w_max_[l]);
    }
    return true;
  }

  /// Output when nothing could be solved: the nominal clipped to the hard bounds. NOT filtered.
  void fallback(Result& out) const {
    for (int l = 0; l < kNu; ++l) out.w_safe[l] = std::clamp(out.w_nom[l], -w_max_[l], w_max_[l]);
    for (int i = 0; i < out.num_barriers; ++i)
      out.barriers[i].margin = out.barriers[i].b - out.barriers[i].a.dot(out.w_safe);
  }

  Model model_;
  SafetyFilterConfig config_;
  Input weights_ = Input::Ones();
  Input w_max_ = Input::Zero();
  PointData points_[MaxPoints];
  LimitData limits_[kMaxStateLimits];
  int num_points_ = 0;
  int num_limits_ = 0;
  bool theorem_backed_ = true;
  bool uncertain_ = false;  ///< some uncertainty is declared: clearances carry margins
  std::vector<std::string> warnings_;
  bool backup_on_ = false;
  BackupCheck<Model, MaxPoints, MaxObstacles> backup_;
  Obstacle used_obstacles_[MaxObstacles];
  SupportPlanes planes_[MaxObstacles];                     ///< of the used obstacles that are not discs, this step
  Obstacle planes_core_[MaxObstacles];                     ///< the core each planes_[k] was made for
  double check_clearance_[MaxPoints * MaxObstacles] = {};  ///< this step's clearances, with the margins
  Input last_u_ = Input::Zero();
  Plan plans_[2];       ///< the committed plan and the one verified at this step
  int committed_ = -1;  ///< plans_ index of the plan committed before this step (-1: none)
  int applied_ = -1;    ///< ... of the plan the last call applied (-1: none verified)
  double blend_ = kStartBlend;
  int second_candidate_ = 0;  ///< which second candidate the next trusted step tries (shield())

  int used_[MaxObstacles] = {};
  int num_used_ = 0;
  int row_of_[kMaxBarriers] = {};
  int barrier_of_[kMaxBarriers] = {};
  double row_scale_[kMaxBarriers] = {};
  Problem hard_problem_;
  Problem relaxed_problem_;
  QpFactorization<kNu + 1> hard_factor_;
  QpFactorization<kNu + 1> relaxed_factor_;
  QpSolver<kNu + 1, kMaxBarriers> hard_;
  QpSolver<kNu + 1, kMaxBarriers> relaxed_;
};

template <class Model, int MaxObstacles, int MaxDegree, int MaxPoints>
SafetyFilter<Model, MaxObstacles, MaxDegree, MaxPoints>::SafetyFilter(const Model& model,
                                                                      const SafetyFilterConfig& config)
    : model_(model), config_(config), hard_(config.qp), relaxed_(config.qp) {
  configure();
}

template <class Model, int MaxObstacles, int MaxDegree, int MaxPoints>
auto SafetyFilter<Model, MaxObstacles, MaxDegree, MaxPoints>::evaluate(const State& x, ObstacleView obstacles,
                                                                       Result& out) -> SafetyStatus {
  out.status = SafetyStatus::kOk;
  reset_flags(out);
  if (!x.allFinite()) {
    out.status = SafetyStatus::kInvalidState;
    return out.status;
  }
  out.status = worst(out.status, select_obstacles(x, obstacles, out));
  typename Flow::State xs;
  propagate_flow<MaxDegree>(model_, x, xs);
  const DeclaredUncertainty& u = config_.uncertainty;
  const double delay_speed = uncertain_ ? delay_speed_bound(model_, x[Model::kV], u) : 0.0;
  int nb = 0;
  Series speed_terms[MaxPoints];  // γ v² per point: shared by its obstacles
  for (int p = 0; p < num_points_; ++p)
    if (points_[p].speed_weight > 0.0) speed_terms[p] = speed_term<Model>(xs, points_[p].speed_weight);
  for (int p = 0; p < num_points_; ++p) {
    const PointData& pd = points_[p];
    const PointSeries<Series> ps(model_.template body_point<Series>(xs, pd.body, pd.offset));
    for (int k = 0; k < num_used_; ++k) {
      const int index = used_[k];
      const Obstacle& o = obstacles[index];
      // The clearance that covers the declared uncertainty (uncertainty.hpp), this obstacle's own errors
      // where it declares them; ρ itself when nothing is declared.
      const double clearance =
          uncertain_ || declares_error(o)
              ? inflated_clearance(pd.clearance, pd.static_margin, u, delay_speed * pd.speed_factor, o.speed_bound(),
                                   obstacle_position_error(o, u) + obstacle_radius_error(o, u))
              : pd.clearance;
      check_clearance_[p * MaxObstacles + k] = clearance;
      Series hs = o.is_disc() ? ps.obstacle_barrier(o, clearance) : ps.shape_barrier(o, planes_[k], clearance);
      if (pd.speed_weight > 0.0) hs -= speed_terms[p];
      Barrier& bd = out.barriers[nb++];
      bd.id = BarrierId{BarrierKind::kObstacle, p, index, true};
      fill(hs, pd.chain, bd);
    }
  }
  for (int s = 0; s < num_limits_; ++s) {
    const LimitData& ld = limits_[s];
    for (int side = 0; side < 2; ++side) {
      const bool upper = side == 0;
      const Series hs = state_limit_barrier(xs[ld.index], ld.limit, upper);
      Barrier& bd = out.barriers[nb++];
      bd.id = BarrierId{BarrierKind::kStateLimit, s, -1, upper};
      fill(hs, ld.chain, bd);
    }
  }
  out.num_barriers = nb;
  if (backup_on_) {
    for (int k = 0; k < num_used_; ++k) used_obstacles_[k] = obstacles[used_[k]];
    backup_.prepare(used_obstacles_, used_, num_used_, check_clearance_);
  }
  out.gains_theorem_backed = theorem_backed_;
  for (int i = 0; i < nb; ++i) {
    const Barrier& bd = out.barriers[i];
    out.inside_safety_distance |= bd.inside;
    out.authority_lost |= bd.authority_lost;
    out.in_level_sets &= bd.in_level_sets;
    out.degree_ok &= bd.degree_ok;
  }
  if (!out.degree_ok) out.status = worst(out.status, SafetyStatus::kRelativeDegreeMismatch);
  return out.status;
}

template <class Model, int MaxObstacles, int MaxDegree, int MaxPoints>
auto SafetyFilter<Model, MaxObstacles, MaxDegree, MaxPoints>::step(const State& x, ObstacleView obstacles,
                                                                   const Input& u_nom, Result& out, const Input* u_last,
                                                                   bool new_step) -> SafetyStatus {
  const auto t0 = std::chrono::steady_clock::now();
  const Input w_nom_given = model_.affine_input(u_nom);
  const bool nominal_ok = w_nom_given.allFinite();
  out.w_nom = nominal_ok ? w_nom_given : Input::Zero();
  SafetyStatus status = evaluate(x, obstacles, out);
  out.nominal_invalid = !nominal_ok;
  if (!nominal_ok) status = worst(status, SafetyStatus::kInvalidNominal);
  out.backup = backup_on_ ? BackupOutcome::kNotRun : BackupOutcome::kOff;
  if (status == SafetyStatus::kInvalidState) {
    fallback(out);
  } else {
    const SafetyStatus qp = solve(out);
    if (qp == SafetyStatus::kQpFailure) {
      fallback(out);
      status = worst(status, qp);
    } else {
      status = worst(status, backup_on_ ? shield(x, u_last ? *u_last : last_u_, qp, out, new_step) : qp);
    }
  }
  out.u_safe = model_.physical_input(out.w_safe);
  last_u_ = out.u_safe;
  out.status = status;
  out.total_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return status;
}

// Compiled once, in the library (cpp/src/instantiations_*.cpp), for both models at the default sizes:
// a translation unit that uses them compiles none of their work again.
extern template class SafetyFilter<Msttr, kObstacleCapacity>;
extern template class SafetyFilter<Ssttr, kObstacleCapacity>;

}  // namespace mcbf
