#pragma once
// The judge of a run: what a trajectory is measured by, sample by sample, whoever produced it — the
// in-process simulator, or an LCM log of mcbf-plant or of a vehicle (judged through the bindings).
// For each sample it records the reference's state, both bodies' poses and the reference's, the
// vehicle's progress along the path and its distance from it (its own projection, independent of
// the controller's), the exact rectangle-to-disc clearances, and the value of every barrier of the model's full
// multi-CBF barrier set (every body point of the scenario and the state limits), whatever scheme ran: runs of different
// schemes are judged by the same functions, and an ECBF run shows what happens to the trailer barriers it does not
// enforce. The reference state a sample is compared with is the one the scenario's reference.mode makes the MPC track:
// the reference at the vehicle's closest point on the path (progress), or at the sample's time (time). Storage is sized
// once; record() does not allocate.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/tracking/progress.hpp"
#include "mcbf/tracking/reference.hpp"

namespace mcbf {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The judged part of a run's log: K samples, no obstacles.
struct JudgedTrajectory {
  std::string model;
  std::vector<std::string> state_names, input_names, barrier_names;
  int num_obstacles = 0;
  Eigen::VectorXd t;                     ///< (K) [s]
  RowMatrix x, x_ref;                    ///< (K, nx); x_ref: what the MPC tracks (see above)
  Eigen::VectorXd path_progress;         ///< (K): arc length of the closest point on the path [m]
  Eigen::VectorXd path_distance;         ///< (K): from the tractor point to the path [m]
  double path_length = 0.0;              ///< [m]
  double path_end[2] = {0.0, 0.0};       ///< the path's end (tractor point) [m]
  double reference_speed = 0.0;          ///< the reference's cruise speed [m/s]
  double finish_distance = 0.0;          ///< the path's end is reached within this [m]
  RowMatrix tractor_pose, trailer_pose;  ///< (K, 3): x, y, heading
  RowMatrix ref_tractor_pose, ref_trailer_pose;
  RowMatrix barrier;                 ///< (K, nb)
  RowMatrix clearance;               ///< (K, 2): min over obstacles, per body [m] (+inf: none)
  RowMatrix clearance_per_obstacle;  ///< (K, 2·no): body-major
  RowMatrix obstacles;               ///< (K, 3·no): x, y, radius per obstacle (a shape's: its growth)
  RowMatrix obstacle_heading;        ///< (K, no): each obstacle's heading [rad] (0 for a disc)
  RowMatrix reference_path;          ///< (P, 2): the reference tractor path, every 0.05 s
  Eigen::VectorXd state_max, input_max;
  std::vector<std::string> gain_warnings;       ///< gains outside Theorem 2 (from the filter)
  bool initial_inside_safety_distance = false;  ///< some barrier < 0 at the first sample: no guarantee
  bool initial_in_level_sets = true;            ///< Theorem 2's condition at the first sample
};

/// The full multi-CBF barrier set of the scenario at its nominal clearances: the judge measures the
/// truth, not the margins a controller adds for its declared uncertainty. Each point's barrier is the
/// geometric one, h = |p − o|² − (ρ + r)², the set the guarantee keeps: the speed term γ v² some rows
/// add is the filter's way of braking early (an inner set), not part of what is safe.
template <class Model>
SafetyFilterConfig nominal_barriers(const Scenario& scenario, const Model& model) {
  SafetyFilterConfig c = filter_config(scenario, model, SafetyScheme::kMultiCbf);
  c.uncertainty = DeclaredUncertainty{};
  for (PointBarrierSpec& p : c.points) p.speed_weight = 0.0;
  return c;
}

/// Fills a JudgedTrajectory of `num_samples` samples among `num_obstacles` obstacles.
template <class Model, int Capacity = kObstacleCapacity>
class TrajectoryJudge {
 public:
  using State = typename Model::State;

  /// Throws std::invalid_argument naming the scenario when there are more obstacles than Capacity.
  /// `truth`, when given, is the vehicle judged (the simulated one where [plant] differs from the
  /// controller's `model`): its poses, clearances and barriers by its geometry; the reference's poses
  /// stay the controller's. It must outlive the judge.
  TrajectoryJudge(const Scenario& scenario, const Model& model, const Reference<Model>& reference, int num_samples,
                  int num_obstacles, JudgedTrajectory& out, const Model* truth = nullptr)
      : model_(truth ? truth : &model),
        reference_model_(model),
        reference_(reference),
        progress_(reference),
        mode_(scenario.reference.mode),
        filter_(*model_, nominal_barriers(scenario, *model_)),
        out_(out),
        no_(num_obstacles) {
    if (num_obstacles > Capacity)
      throw std::invalid_argument(scenario.source + ": obstacles: " + std::to_string(num_obstacles) +
                                  " obstacles, more than the capacity " + std::to_string(Capacity));
    constexpr int nx = Model::kNx;
    const int K = num_samples;
    out.model = Model::kName;
    out.state_names.clear();
    out.input_names.clear();
    for (int i = 0; i < nx; ++i) out.state_names.push_back(Model::state_name(i));
    for (int i = 0; i < Model::kNu; ++i) out.input_names.push_back(Model::input_name(i));
    out.num_obstacles = num_obstacles;
    out.t.resize(K);
    out.x.resize(K, nx);
    out.x_ref.resize(K, nx);
    out.path_progress.resize(K);
    out.path_distance.resize(K);
    out.path_length = reference.path().length();
    out.reference_speed = reference.config().speed;
    out.finish_distance = scenario.progress.finish_distance;
    const auto& distance = reference.grid_distance();
    const std::size_t end =
        std::lower_bound(distance.begin(), distance.end(), out.path_length - 1e-9) - distance.begin();
    const State& x_end = reference.grid_states()[std::min(end, distance.size() - 1)];
    out.path_end[0] = x_end[Model::kX1];
    out.path_end[1] = x_end[Model::kY1];
    for (RowMatrix* p : {&out.tractor_pose, &out.trailer_pose, &out.ref_tractor_pose, &out.ref_trailer_pose})
      p->resize(K, 3);
    out.clearance.resize(K, 2);
    out.clearance_per_obstacle.resize(K, 2 * num_obstacles);
    out.obstacles.resize(K, 3 * num_obstacles);
    out.obstacle_heading.resize(K, num_obstacles);
    out.state_max = model.state_max();
    out.input_max = model.input_max();
    out.gain_warnings = filter_.gain_warnings();
    out.barrier_names.clear();
    out.barrier.resize(K, 0);  // its columns: at the first record(), when the set's size is known
    const double t_end = reference.duration();
    const int P = static_cast<int>(std::ceil(t_end / 0.05)) + 1;
    out.reference_path.resize(P, 2);
    for (int p = 0; p < P; ++p) {
      const State xr = reference.state(std::min(p * 0.05, t_end));
      out.reference_path(p, 0) = xr[Model::kX1];
      out.reference_path(p, 1) = xr[Model::kY1];
    }
  }

  /// Sample k: the state x at time t among `obstacles` (num_obstacles of them, as they are at t).
  void record(int k, double t, const State& x, ObstacleView obstacles) {
    JudgedTrajectory& o = out_;
    o.t[k] = t;
    o.x.row(k) = x.transpose();
    const PathLocation& place = progress_.locate(x);
    o.path_progress[k] = place.arc_length;
    o.path_distance[k] = place.distance;
    const State xr = reference_.state(mode_ == ReferenceMode::kProgress ? place.time : t);
    o.x_ref.row(k) = xr.transpose();
    const Body bodies[2] = {Body::kTractor, Body::kTrailer};
    RowMatrix* poses[2] = {&o.tractor_pose, &o.trailer_pose};
    RowMatrix* ref_poses[2] = {&o.ref_tractor_pose, &o.ref_trailer_pose};
    for (int b = 0; b < 2; ++b) {
      const Pose2<double> q = model_->pose(x, bodies[b]);
      const Pose2<double> qr = reference_model_.pose(xr, bodies[b]);
      poses[b]->row(k) << q.x, q.y, q.heading;
      ref_poses[b]->row(k) << qr.x, qr.y, qr.heading;
      double worst = INFINITY;
      for (int j = 0; j < no_; ++j) {
        const double d = clearance(*model_, x, bodies[b], obstacles[j]);
        o.clearance_per_obstacle(k, b * no_ + j) = d;
        worst = std::min(worst, d);
      }
      o.clearance(k, b) = worst;
    }
    for (int j = 0; j < no_; ++j) {
      o.obstacles.row(k).segment<3>(3 * j) << obstacles[j].x, obstacles[j].y, obstacles[j].radius;
      o.obstacle_heading(k, j) = obstacles[j].heading;
    }

    filter_.evaluate(x, obstacles, judged_);
    if (k == 0) {
      // Sized at the first sample, before which the set's size is not known (heap use, once).
      o.barrier.resize(o.t.size(), judged_.num_barriers);
      o.barrier_names.clear();
      for (int i = 0; i < judged_.num_barriers; ++i)
        o.barrier_names.push_back(filter_.barrier_name(judged_.barriers[i].id));
      o.initial_inside_safety_distance = judged_.inside_safety_distance;
      o.initial_in_level_sets = judged_.in_level_sets;
    }
    for (int i = 0; i < o.barrier.cols(); ++i) o.barrier(k, i) = i < judged_.num_barriers ? judged_.barriers[i].h : NAN;
  }

 private:
  const Model* model_;
  Model reference_model_;
  const Reference<Model>& reference_;
  PathProgress<Model> progress_;
  ReferenceMode mode_;
  SafetyFilter<Model, Capacity> filter_;
  typename SafetyFilter<Model, Capacity>::Result judged_{};
  JudgedTrajectory& out_;
  int no_;
};

}  // namespace mcbf
