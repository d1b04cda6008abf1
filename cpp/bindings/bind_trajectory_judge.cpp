// judge_trajectory: the simulator's judge applied to a trajectory recorded elsewhere (an LCM log of
// mcbf-plant or of a vehicle). For each sample (t_k, x_k, obstacles_k) it computes what
// mcbf::simulate records on its sub-step grid — reference state, both bodies' poses and the
// reference's, the full multi-CBF barrier set of the model (whatever scheme ran), the exact
// rectangle-to-disc clearances — with the same calls in the same order, so a lock-step LCM run and
// the in-process run of a scenario are judged identically (tests/python/test_lcm_integration.py).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "convert.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/geometry.hpp"
#include "mcbf/simulator.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::RowMatrix;

template <class Model>
py::dict judge(const mcbf::Scenario& scenario, const Eigen::VectorXd& t, const RowMatrix& x,
               const py::array_t<double, py::array::c_style | py::array::forcecast>& obstacles) {
  constexpr int kCapacity = 32;  // the simulator's
  constexpr int nx = Model::kNx;
  using State = typename Model::State;
  const int K = static_cast<int>(t.size());
  if (x.rows() != K || x.cols() != nx)
    throw py::value_error("x: expected shape (" + std::to_string(K) + ", " + std::to_string(nx) + "), got (" +
                          std::to_string(x.rows()) + ", " + std::to_string(x.cols()) + ")");
  if (obstacles.ndim() != 3 || obstacles.shape(0) != K || obstacles.shape(2) != 5)
    throw py::value_error("obstacles: expected shape (" + std::to_string(K) + ", no, 5) [x, y, radius, vx, vy], got " +
                          mcbf::bindings::shape_of(obstacles));
  const int no = static_cast<int>(obstacles.shape(1));
  if (no > kCapacity)
    throw py::value_error("obstacles: " + std::to_string(no) + " obstacles, more than the capacity " +
                          std::to_string(kCapacity));
  if (!x.allFinite()) throw py::value_error("x: expected finite numbers");
  auto ob = obstacles.unchecked<3>();

  const Model model = mcbf::ScenarioModel<Model>::make(scenario);
  const mcbf::Reference<Model> reference(model, mcbf::reference_config(scenario), scenario.source + ": reference");
  mcbf::SafetyFilter<Model, kCapacity> judge(model, mcbf::filter_config(scenario, model, mcbf::SafetyScheme::kMultiCbf));
  typename mcbf::SafetyFilter<Model, kCapacity>::Result judged{};

  RowMatrix x_ref(K, nx), tractor(K, 3), trailer(K, 3), ref_tractor(K, 3), ref_trailer(K, 3), clearance(K, 2),
      per_obstacle(K, 2 * no), obs_out(K, 3 * no), barrier;
  std::vector<std::string> names;
  bool initial_inside = false, initial_level_sets = true;
  std::vector<mcbf::Obstacle> now(no);
  {
    py::gil_scoped_release release;
    for (int k = 0; k < K; ++k) {
      for (int j = 0; j < no; ++j) {
        now[j] = mcbf::Obstacle{ob(k, j, 0), ob(k, j, 1), ob(k, j, 2), ob(k, j, 3), ob(k, j, 4)};
        if (!now[j].is_valid()) {
          py::gil_scoped_acquire acquire;
          throw py::value_error("obstacles[" + std::to_string(k) + ", " + std::to_string(j) +
                                "]: expected finite numbers and radius > 0");
        }
      }
      const mcbf::ObstacleView view{now.data(), no};
      const State xk = x.row(k).transpose();
      const State xr = reference.state(t[k]);
      x_ref.row(k) = xr.transpose();
      const mcbf::Body bodies[2] = {mcbf::Body::kTractor, mcbf::Body::kTrailer};
      RowMatrix* poses[2] = {&tractor, &trailer};
      RowMatrix* ref_poses[2] = {&ref_tractor, &ref_trailer};
      for (int b = 0; b < 2; ++b) {
        const mcbf::Pose2<double> q = model.pose(xk, bodies[b]);
        const mcbf::Pose2<double> qr = model.pose(xr, bodies[b]);
        poses[b]->row(k) << q.x, q.y, q.heading;
        ref_poses[b]->row(k) << qr.x, qr.y, qr.heading;
        double worst = INFINITY;
        for (int j = 0; j < no; ++j) {
          const double d = mcbf::clearance(model, xk, bodies[b], now[j]);
          per_obstacle(k, b * no + j) = d;
          worst = std::min(worst, d);
        }
        clearance(k, b) = worst;
      }
      for (int j = 0; j < no; ++j) obs_out.row(k).segment<3>(3 * j) << now[j].x, now[j].y, now[j].radius;
      judge.evaluate(xk, view, judged);
      if (k == 0) {
        barrier.resize(K, judged.num_barriers);
        for (int i = 0; i < judged.num_barriers; ++i) names.push_back(judge.barrier_name(judged.barriers[i].id));
        initial_inside = judged.inside_safety_distance;
        initial_level_sets = judged.in_level_sets;
      }
      for (int i = 0; i < barrier.cols(); ++i) barrier(k, i) = i < judged.num_barriers ? judged.barriers[i].h : NAN;
    }
  }
  const double t_ref_end = reference.duration();
  const int P = static_cast<int>(std::ceil(t_ref_end / 0.05)) + 1;
  RowMatrix path(P, 2);
  for (int p = 0; p < P; ++p) {
    const State xr = reference.state(std::min(p * 0.05, t_ref_end));
    path(p, 0) = xr[Model::kX1];
    path(p, 1) = xr[Model::kY1];
  }
  std::vector<std::string> state_names, input_names;
  for (int i = 0; i < nx; ++i) state_names.push_back(Model::state_name(i));
  for (int i = 0; i < Model::kNu; ++i) input_names.push_back(Model::input_name(i));

  py::dict d;
  d["model"] = std::string(Model::kName);
  d["state_names"] = state_names;
  d["input_names"] = input_names;
  d["barrier_names"] = names;
  d["num_obstacles"] = no;
  d["x_ref"] = x_ref;
  d["tractor_pose"] = tractor;
  d["trailer_pose"] = trailer;
  d["ref_tractor_pose"] = ref_tractor;
  d["ref_trailer_pose"] = ref_trailer;
  d["barrier"] = barrier;
  d["clearance"] = clearance;
  d["clearance_per_obstacle"] = per_obstacle;
  d["obstacles"] = obs_out;
  d["reference_path"] = path;
  d["state_max"] = Eigen::VectorXd(model.state_max());
  d["input_max"] = Eigen::VectorXd(model.input_max());
  d["gain_warnings"] = judge.gain_warnings();
  d["initial_inside_safety_distance"] = initial_inside;
  d["initial_in_level_sets"] = initial_level_sets;
  return d;
}

}  // namespace

MCBF_BINDING(65, trajectory_judge) {
  m.def(
      "judge_trajectory",
      [](const mcbf::Scenario& scenario, mcbf::ModelKind model, py::handle t, py::handle x, py::handle obstacles) {
        const Eigen::VectorXd tv = py::cast<Eigen::VectorXd>(py::array_t<double, py::array::forcecast>::ensure(t));
        if (!tv.allFinite()) throw py::value_error("t: expected finite numbers");
        const Eigen::MatrixXd xm = mcbf::bindings::matrix_arg(x, "x");
        const RowMatrix xr = xm;
        auto ob = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obstacles);
        if (!ob) throw py::value_error("obstacles: expected an array of shape (K, no, 5)");
        if (model == mcbf::ModelKind::kMsttr) return judge<mcbf::Msttr>(scenario, tv, xr, ob);
        return judge<mcbf::Ssttr>(scenario, tv, xr, ob);
      },
      py::arg("scenario"), py::arg("model"), py::arg("t"), py::arg("x"), py::arg("obstacles"),
      "Judges a recorded trajectory as the simulator judges its own: t (K,) [s], x (K, nx), obstacles\n"
      "(K, no, 5) [x, y, radius, vx, vy] at each t. Returns a dict with the Run's judged fields (x_ref,\n"
      "poses, barrier, barrier_names, clearance, clearance_per_obstacle, obstacles, reference_path, ...).");
}
