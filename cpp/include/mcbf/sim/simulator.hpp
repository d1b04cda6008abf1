#pragma once
// The closed-loop simulator: the controller at its period, the plant (plant.hpp) integrated with RK4
// at a fine sub-step with the input held, static and constant-velocity obstacle discs. The simulated
// world may differ from the controller's: its own vehicle ([plant]), what the controller is given
// of it (sensing.hpp) and how its commands are carried out (actuation.hpp); the log keeps what the
// controller saw beside the truth it is judged by. It records on
// the sub-step grid everything a run is judged by (judge.hpp), the nominal and applied inputs, and
// per control step the statuses, QP iterations and solve times. The log is allocated once before the
// loop; the loop itself only calls allocation-free steps.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/controller.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/sim/actuation.hpp"
#include "mcbf/sim/judge.hpp"
#include "mcbf/sim/plant.hpp"
#include "mcbf/sim/sensing.hpp"

namespace mcbf {

/// Everything one simulated run recorded: the judged trajectory (K samples on the sub-step grid)
/// and the controller's side (M control steps).
struct SimulationLog : JudgedTrajectory {
  std::string scenario, scheme;
  RowMatrix u_nom, u_safe;                                    ///< (K, nu), held over each control period
  Eigen::VectorXd control_t;                                  ///< (M)
  Eigen::VectorXi status, mpc_status, filter_status;          ///< (M)
  Eigen::VectorXi relaxed, guarantee;                         ///< (M) 0/1
  Eigen::VectorXd step_time_us, filter_time_us, mpc_time_us;  ///< (M)
  Eigen::MatrixXi qp_iterations;                              ///< (M, 2): MPC, safety filter
  // The controller's own view of its progress (Command), per control step (M).
  Eigen::VectorXd reference_time, progress, stalled_for;
  Eigen::VectorXi blocked, finished;     ///< (M) 0/1
  Eigen::VectorXi on_detour, no_detour;  ///< (M) 0/1
  Eigen::VectorXd detour_offset;         ///< (M) [m]
  std::vector<std::string> blocking;     ///< (M): when blocked, the barriers holding it ("a, b")
  /// (M, 2(N+1)): the MPC's plan being followed at each control step, its predicted tractor points
  /// x_0, y_0, ..., x_N, y_N [m] (NaN before the MPC first ran).
  RowMatrix predicted_xy;
  /// (M, nr): each safety-QP row's margin b − a·w_safe at the step (>= 0: the row holds), in the
  /// filter's order, named by margin_names (NaN where a step had no such row, and without a filter).
  RowMatrix margins;
  std::vector<std::string> margin_names;
  // What the controller was given ([sensing]) beside the truth (x, obstacles), per control step (M).
  RowMatrix measured_x;                  ///< (M, nx): the state it stepped on (the last one when dropped)
  RowMatrix seen_obstacles;              ///< (M, 3·no): x, y, radius as it was told
  Eigen::VectorXi dropped;               ///< (M) 0/1: the measurement was lost, the last command held
  Eigen::VectorXi uncertainty_exceeded;  ///< (M) 0/1: Command::uncertainty_exceeded
  Eigen::VectorXi covered;               ///< (M) 0/1: Command::guarantee_covers_uncertainty
  // What the backup check did, per control step (M): its BackupOutcome (kOff without a filter) and the
  // trajectories it integrated.
  Eigen::VectorXi backup, backup_checks;
  // What the check found first on the QP's answer when it rejected it (a BackupViolation; kNone when
  // it was verified with the plan's manoeuvre, or not checked).
  Eigen::VectorXi backup_violation;
};

/// Simulates `scenario` with `Model` under `scheme`. Throws std::invalid_argument on a scenario that
/// does not fit (naming the key); the run itself never throws.
template <class Model, int Capacity = kObstacleCapacity>
SimulationLog simulate(const Scenario& scenario, SafetyScheme scheme) {
  using Input = typename Model::Input;
  Controller<Model, Capacity> controller(scenario, scheme);
  const Model& model = controller.model();
  const PlantClock clock(scenario, controller.period());
  const int K = clock.num_samples(), M = clock.num_control_steps();
  const int no = static_cast<int>(scenario.obstacles.size());

  SimulationLog log;
  // The simulated vehicle ([plant]) is integrated and judged; the controller keeps its own model.
  const Model truth = ScenarioModel<Model>::make_plant(scenario);
  TrajectoryJudge<Model, Capacity> judge(scenario, model, controller.reference(), K, no, log, &truth);
  log.scenario = scenario.name;
  log.scheme = to_string(scheme);
  log.u_nom.resize(K, Model::kNu);
  log.u_safe.resize(K, Model::kNu);
  log.control_t.resize(M);
  for (Eigen::VectorXi* v : {&log.status, &log.mpc_status, &log.filter_status, &log.relaxed, &log.guarantee})
    v->resize(M);
  for (Eigen::VectorXd* v :
       {&log.step_time_us, &log.filter_time_us, &log.mpc_time_us, &log.reference_time, &log.progress, &log.stalled_for})
    v->resize(M);
  for (Eigen::VectorXi* v : {&log.blocked, &log.finished, &log.on_detour, &log.no_detour}) v->resize(M);
  log.detour_offset.resize(M);
  log.qp_iterations.resize(M, 2);
  // The blocking barriers' ids, named after the loop (names are strings: no allocation in the loop).
  std::vector<std::array<BarrierId, kMaxBlockingBarriers>> blocking(M);
  std::vector<int> num_blocking(M, 0);
  using Control = Controller<Model, Capacity>;
  constexpr int kPlan = Control::Mpc::kHorizon + 1;
  constexpr int kRows = Control::Filter::kMaxBarriers;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  log.predicted_xy = RowMatrix::Constant(M, 2 * kPlan, nan);
  RowMatrix margins = RowMatrix::Constant(M, kRows, nan);
  std::array<BarrierId, kRows> row_ids{};  // the first filtered step's rows name the columns
  int num_rows = -1;

  log.measured_x.resize(M, Model::kNx);
  log.seen_obstacles.resize(M, 3 * no);
  for (Eigen::VectorXi* v : {&log.dropped, &log.uncertainty_exceeded, &log.covered}) v->resize(M);
  log.backup = Eigen::VectorXi::Constant(M, static_cast<int>(BackupOutcome::kOff));
  log.backup_checks = Eigen::VectorXi::Zero(M);
  log.backup_violation = Eigen::VectorXi::Zero(M);

  Plant<Model> plant(truth, controller.initial_state(), clock.substep());
  Sensing<Model> sensing(scenario, no, clock.substep());
  Actuation<Model> actuation(scenario.actuation, clock.substep());
  std::vector<Obstacle> now(scenario.obstacles);
  typename Model::State seen_x = controller.initial_state();
  ObstacleView seen{now.data(), no};
  Input u_nom = Input::Zero();
  Input command = Input::Zero();
  int m = 0;
  for (int k = 0; k < K; ++k) {
    const double t = clock.time(k);
    for (int j = 0; j < no; ++j) now[j] = scenario.obstacles[j].advanced(t);
    const ObstacleView view{now.data(), no};
    sensing.record(k, plant.state());
    if (clock.is_control_instant(k) && m < M) {
      bool measured = true;
      if (sensing.exact()) {
        seen_x = plant.state();
        seen = view;
      } else {
        measured = sensing.measure(k, t, seen_x, seen);
      }
      // A lost measurement: the controller is not called, the last command stays in force.
      const Command<Model>& c = measured ? controller.step(t, seen_x, seen) : controller.last_command();
      if (measured) command = c.u_safe;
      log.dropped[m] = measured ? 0 : 1;
      log.measured_x.row(m) = seen_x.transpose();
      for (int j = 0; j < no; ++j) log.seen_obstacles.row(m).segment<3>(3 * j) << seen[j].x, seen[j].y, seen[j].radius;
      log.uncertainty_exceeded[m] = c.uncertainty_exceeded ? 1 : 0;
      log.covered[m] = c.guarantee_covers_uncertainty ? 1 : 0;
      u_nom = c.u_nom;
      log.control_t[m] = t;
      log.status[m] = static_cast<int>(c.status);
      log.mpc_status[m] = static_cast<int>(c.mpc_status);
      log.filter_status[m] = static_cast<int>(c.filter_status);
      log.relaxed[m] = c.status == ControllerStatus::kRelaxed ? 1 : 0;
      log.guarantee[m] = c.guarantee_holds ? 1 : 0;
      log.step_time_us[m] = c.step_time_us;
      log.filter_time_us[m] = c.filter_time_us;
      log.mpc_time_us[m] = c.mpc_time_us;
      log.qp_iterations(m, 0) = c.mpc_iterations;
      log.qp_iterations(m, 1) = c.filter_iterations;
      log.reference_time[m] = c.reference_time;
      log.progress[m] = c.progress;
      log.stalled_for[m] = c.stalled_for;
      log.blocked[m] = c.blocked ? 1 : 0;
      log.finished[m] = c.finished ? 1 : 0;
      log.on_detour[m] = c.on_detour ? 1 : 0;
      log.no_detour[m] = c.no_detour ? 1 : 0;
      log.detour_offset[m] = c.detour_offset;
      num_blocking[m] = c.num_blocking;
      for (int i = 0; i < c.num_blocking; ++i) blocking[m][i] = c.blocking[i];
      if (c.mpc_ran || m > 0) {
        const auto& plan = controller.mpc().result().states;
        for (int j = 0; j < kPlan; ++j) {
          log.predicted_xy(m, 2 * j) = plan(Model::kX1, j);
          log.predicted_xy(m, 2 * j + 1) = plan(Model::kY1, j);
        }
      }
      if (c.filtered) {
        const auto& r = controller.filter_result();
        log.backup[m] = static_cast<int>(r.backup);
        log.backup_checks[m] = r.backup_checks;
        log.backup_violation[m] = static_cast<int>(r.backup_rejected.violation);
        if (num_rows < 0) {
          num_rows = r.num_barriers;
          for (int i = 0; i < num_rows; ++i) row_ids[i] = r.barriers[i].id;
        }
        for (int i = 0; i < std::min(num_rows, r.num_barriers); ++i)
          if (r.barriers[i].id == row_ids[i]) margins(m, i) = r.barriers[i].margin;
      }
      if (measured) controller.plan();  // detour.deferred: the look-ahead, once the command is out
      ++m;
    }
    plant.apply(actuation.step(k, command));
    judge.record(k, t, plant.state(), view);
    log.u_nom.row(k) = u_nom.transpose();
    log.u_safe.row(k) = plant.input().transpose();
    if (k + 1 < K) plant.advance();
  }
  num_rows = std::max(num_rows, 0);
  log.margins = margins.leftCols(num_rows);
  for (int i = 0; i < num_rows; ++i) log.margin_names.push_back(controller.filter().barrier_name(row_ids[i]));
  log.blocking.resize(M);
  for (int j = 0; j < M; ++j)
    for (int i = 0; i < num_blocking[j]; ++i)
      log.blocking[j] += (i ? ", " : "") + controller.filter().barrier_name(blocking[j][i]);
  return log;
}

/// Simulates `scenario` with the model and scheme given. A template (called as a plain function) so
/// that it, and the simulator and controller of both models with it, is compiled only where it is
/// called: as an inline function it cost every file that includes this header a minute of compiling.
template <int Capacity = kObstacleCapacity>
SimulationLog simulate(const Scenario& scenario, ModelKind model, SafetyScheme scheme) {
  if (model == ModelKind::kMsttr) return simulate<Msttr, Capacity>(scenario, scheme);
  return simulate<Ssttr, Capacity>(scenario, scheme);
}

// Compiled once, in the library (cpp/src/instantiations_*.cpp), for both models at the default sizes:
// a translation unit that uses them compiles none of their work again.
extern template SimulationLog simulate<Msttr, kObstacleCapacity>(const Scenario&, SafetyScheme);
extern template SimulationLog simulate<Ssttr, kObstacleCapacity>(const Scenario&, SafetyScheme);

}  // namespace mcbf
