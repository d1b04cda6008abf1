// judge_trajectory: the simulator's judge (mcbf/sim/judge.hpp) applied to a trajectory recorded
// elsewhere (an LCM log of mcbf-plant or of a vehicle), so that a lock-step LCM run and the
// in-process run of a scenario are judged identically (tests/python/test_lcm_integration.py).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "convert.hpp"
#include "judged_dict.hpp"
#include "mcbf/sim/judge.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::RowMatrix;

template <class Model>
py::dict judge(const mcbf::Scenario& scenario, const Eigen::VectorXd& t, const RowMatrix& x,
               const py::array_t<double, py::array::c_style | py::array::forcecast>& obstacles) {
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
  if (no > mcbf::kObstacleCapacity)
    throw py::value_error("obstacles: " + std::to_string(no) + " obstacles, more than the capacity " +
                          std::to_string(mcbf::kObstacleCapacity));
  if (!x.allFinite()) throw py::value_error("x: expected finite numbers");
  auto ob = obstacles.unchecked<3>();

  const Model model = mcbf::ScenarioModel<Model>::make(scenario);
  const mcbf::Reference<Model> reference(model, mcbf::reference_config(scenario), scenario.source + ": reference");
  mcbf::JudgedTrajectory judged;
  const Model truth = mcbf::ScenarioModel<Model>::make_plant(scenario);  // the vehicle driven: [plant]'s
  mcbf::TrajectoryJudge<Model> judge(scenario, model, reference, K, no, judged, &truth);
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
      const State xk = x.row(k).transpose();
      judge.record(k, t[k], xk, mcbf::ObstacleView{now.data(), no});
    }
  }
  return mcbf::bindings::judged_dict(judged);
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
