#pragma once
// The closed-loop simulator: the controller at its period, the plant integrated with RK4 at a fine
// sub-step with the input held, static and constant-velocity obstacle discs. It records on the
// sub-step grid everything a run is judged by — states, both bodies' poses and the reference's,
// nominal and applied inputs, every barrier's value, the exact rectangle-to-disc clearances — and
// per control step the statuses, QP iterations and solve times.
//
// Barrier values are those of the model's full multi-CBF barrier set (every body point of the
// scenario and the state limits) whatever scheme runs, so runs of different schemes are judged by
// the same functions: an ECBF run shows what happens to the trailer barriers it does not enforce.
// The log is allocated once before the loop; the loop itself only calls allocation-free steps.

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/controller.hpp"
#include "mcbf/geometry.hpp"
#include "mcbf/integrate.hpp"
#include "mcbf/scenario.hpp"

namespace mcbf {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Everything one simulated run recorded. K samples on the sub-step grid, M control steps.
struct SimulationLog {
  std::string scenario, model, scheme;
  std::vector<std::string> state_names, input_names, barrier_names;
  int num_obstacles = 0;
  Eigen::VectorXd t;                        ///< (K)
  RowMatrix x, x_ref;                       ///< (K, nx)
  RowMatrix tractor_pose, trailer_pose;     ///< (K, 3)
  RowMatrix ref_tractor_pose, ref_trailer_pose;
  RowMatrix u_nom, u_safe;                  ///< (K, nu), held over each control period
  RowMatrix barrier;                        ///< (K, nb)
  RowMatrix clearance;                      ///< (K, 2): min over obstacles, per body [m]
  RowMatrix clearance_per_obstacle;         ///< (K, 2·no): body-major
  RowMatrix obstacles;                      ///< (K, 3·no): x, y, radius per obstacle
  Eigen::VectorXd control_t;                ///< (M)
  Eigen::VectorXi status, mpc_status, filter_status;  ///< (M)
  Eigen::VectorXi relaxed, guarantee;       ///< (M) 0/1
  Eigen::VectorXd step_time_us, filter_time_us, mpc_time_us;  ///< (M)
  Eigen::MatrixXi qp_iterations;            ///< (M, 2): MPC, safety filter
  RowMatrix reference_path;                 ///< (P, 2): the reference tractor path
  Eigen::VectorXd state_max, input_max;
  std::vector<std::string> gain_warnings;   ///< gains outside Theorem 2 (from the filter)
  bool initial_inside_safety_distance = false;  ///< some barrier < 0 at t = 0: no guarantee
  bool initial_in_level_sets = true;            ///< Theorem 2's condition at t = 0
};

/// Simulates `scenario` with `Model` under `scheme`. Throws std::invalid_argument on a scenario that
/// does not fit (naming the key); the run itself never throws.
template <class Model, int Capacity = 32>
SimulationLog simulate(const Scenario& scenario, SafetyScheme scheme) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  constexpr int nx = Model::kNx, nu = Model::kNu;
  Controller<Model, Capacity> controller(scenario, scheme);
  const Model& model = controller.model();
  const Reference<Model>& reference = controller.reference();
  // The judge: the full multi-CBF barrier set of this model, evaluated (not enforced) on the grid.
  SafetyFilter<Model, Capacity> judge(model, filter_config(scenario, model, SafetyScheme::kMultiCbf));
  typename SafetyFilter<Model, Capacity>::Result judged{};

  const double dt = scenario.simulation.substep;
  const double period = controller.period();
  const int per_control = static_cast<int>(std::lround(period / dt));
  if (per_control < 1 || std::abs(per_control * dt - period) > 1e-9 * period)
    throw std::invalid_argument(scenario.source + ": simulation.substep = " + std::to_string(dt) +
                                ": must divide the control period " + std::to_string(period) + " s");
  const int K = static_cast<int>(std::floor(scenario.simulation.duration / dt + 1e-9)) + 1;
  const int M = (K - 1) / per_control + 1;
  const int no = static_cast<int>(scenario.obstacles.size());
  if (no > Capacity)
    throw std::invalid_argument(scenario.source + ": obstacles: " + std::to_string(no) +
                                " obstacles, more than the capacity " + std::to_string(Capacity));

  SimulationLog log;
  log.scenario = scenario.name;
  log.model = Model::kName;
  log.scheme = to_string(scheme);
  for (int i = 0; i < nx; ++i) log.state_names.push_back(Model::state_name(i));
  for (int i = 0; i < nu; ++i) log.input_names.push_back(Model::input_name(i));
  log.num_obstacles = no;
  log.t.resize(K);
  log.x.resize(K, nx);
  log.x_ref.resize(K, nx);
  log.tractor_pose.resize(K, 3);
  log.trailer_pose.resize(K, 3);
  log.ref_tractor_pose.resize(K, 3);
  log.ref_trailer_pose.resize(K, 3);
  log.u_nom.resize(K, nu);
  log.u_safe.resize(K, nu);
  log.clearance.resize(K, 2);
  log.clearance_per_obstacle.resize(K, 2 * no);
  log.obstacles.resize(K, 3 * no);
  log.control_t.resize(M);
  log.status.resize(M);
  log.mpc_status.resize(M);
  log.filter_status.resize(M);
  log.relaxed.resize(M);
  log.guarantee.resize(M);
  log.step_time_us.resize(M);
  log.filter_time_us.resize(M);
  log.mpc_time_us.resize(M);
  log.qp_iterations.resize(M, 2);
  log.state_max = model.state_max();
  log.input_max = model.input_max();
  log.gain_warnings = controller.filter().gain_warnings();

  const double t_ref_end = reference.duration();
  const int P = static_cast<int>(std::ceil(t_ref_end / 0.05)) + 1;
  log.reference_path.resize(P, 2);
  for (int p = 0; p < P; ++p) {
    const State xr = reference.state(std::min(p * 0.05, t_ref_end));
    log.reference_path(p, 0) = xr[Model::kX1];
    log.reference_path(p, 1) = xr[Model::kY1];
  }

  std::vector<Obstacle> now(scenario.obstacles);
  State x = initial_state(scenario, model, reference);
  Input u_safe = Input::Zero(), u_nom = Input::Zero();
  int m = 0;
  for (int k = 0; k < K; ++k) {
    // Time on a whole-microsecond grid, as LCM's utime carries it: a lock-step run through
    // mcbf-plant and mcbf-controller (t = utime / 1e6) then sees bit-identical times (issue 7).
    const double t = static_cast<double>(std::llround(k * dt * 1e6)) / 1e6;
    for (int j = 0; j < no; ++j) now[j] = scenario.obstacles[j].advanced(t);
    const ObstacleView view{now.data(), no};
    if (k % per_control == 0 && m < M) {
      const Command<Model>& c = controller.step(t, x, view);
      u_safe = c.u_safe;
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
      ++m;
    }
    log.t[k] = t;
    log.x.row(k) = x.transpose();
    const State xr = reference.state(t);
    log.x_ref.row(k) = xr.transpose();
    const Body bodies[2] = {Body::kTractor, Body::kTrailer};
    RowMatrix* poses[2] = {&log.tractor_pose, &log.trailer_pose};
    RowMatrix* ref_poses[2] = {&log.ref_tractor_pose, &log.ref_trailer_pose};
    for (int b = 0; b < 2; ++b) {
      const Pose2<double> q = model.pose(x, bodies[b]);
      const Pose2<double> qr = model.pose(xr, bodies[b]);
      poses[b]->row(k) << q.x, q.y, q.heading;
      ref_poses[b]->row(k) << qr.x, qr.y, qr.heading;
      double worst = INFINITY;
      for (int j = 0; j < no; ++j) {
        const double d = clearance(model, x, bodies[b], now[j]);
        log.clearance_per_obstacle(k, b * no + j) = d;
        worst = std::min(worst, d);
      }
      log.clearance(k, b) = worst;
    }
    for (int j = 0; j < no; ++j) log.obstacles.row(k).segment<3>(3 * j) << now[j].x, now[j].y, now[j].radius;
    log.u_nom.row(k) = u_nom.transpose();
    log.u_safe.row(k) = u_safe.transpose();

    judge.evaluate(x, view, judged);
    if (k == 0) {
      log.barrier.resize(K, judged.num_barriers);
      for (int i = 0; i < judged.num_barriers; ++i) log.barrier_names.push_back(judge.barrier_name(judged.barriers[i].id));
      log.initial_inside_safety_distance = judged.inside_safety_distance;
      log.initial_in_level_sets = judged.in_level_sets;
    }
    for (int i = 0; i < log.barrier.cols(); ++i)
      log.barrier(k, i) = i < judged.num_barriers ? judged.barriers[i].h : NAN;

    if (k + 1 < K) {
      State next;
      if (rk4_step(model, x, u_safe, dt, next) == IntegrateStatus::kOk) x = next;
    }
  }
  return log;
}

/// Simulates `scenario` with the model and scheme given.
inline SimulationLog simulate(const Scenario& scenario, ModelKind model, SafetyScheme scheme) {
  if (model == ModelKind::kMsttr) return simulate<Msttr>(scenario, scheme);
  return simulate<Ssttr>(scenario, scheme);
}

}  // namespace mcbf
