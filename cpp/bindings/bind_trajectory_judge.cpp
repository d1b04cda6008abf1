// judge_trajectory: the simulator's judge (mcbf/sim/judge.hpp) applied to a trajectory recorded
// elsewhere (an LCM log of mcbf-plant or of a vehicle), so that a lock-step LCM run and the
// in-process run of a scenario are judged identically (tests/python/test_lcm_integration.py).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "convert.hpp"
#include "judged_dict.hpp"
#include "mcbf/sim/judge.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

using mcbf::RowMatrix;

/// The obstacles at each sample: discs from a (K, no, 5) array, or any shape from K lists of no Obstacles.
struct SampledObstacles {
  int no = 0;
  std::vector<mcbf::Obstacle> all;  // K × no, sample after sample
};

SampledObstacles discs_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& obstacles, int K) {
  if (obstacles.ndim() != 3 || obstacles.shape(0) != K || obstacles.shape(2) != 5)
    throw py::value_error("obstacles: expected shape (" + std::to_string(K) + ", no, 5) [x, y, radius, vx, vy], got " +
                          mcbf::bindings::shape_of(obstacles));
  SampledObstacles s;
  s.no = static_cast<int>(obstacles.shape(1));
  auto ob = obstacles.unchecked<3>();
  s.all.reserve(static_cast<std::size_t>(K) * static_cast<std::size_t>(s.no));
  for (int k = 0; k < K; ++k)
    for (int j = 0; j < s.no; ++j) {
      s.all.push_back(mcbf::Obstacle{ob(k, j, 0), ob(k, j, 1), ob(k, j, 2), ob(k, j, 3), ob(k, j, 4)});
      if (!s.all.back().is_valid())
        throw py::value_error("obstacles[" + std::to_string(k) + ", " + std::to_string(j) +
                              "]: expected finite numbers and radius > 0");
    }
  return s;
}

SampledObstacles shapes_of(const std::vector<std::vector<mcbf::Obstacle>>& obstacles, int K) {
  if (static_cast<int>(obstacles.size()) != K)
    throw py::value_error("obstacles: " + std::to_string(obstacles.size()) + " lists of Obstacles, expected one per " +
                          "sample (" + std::to_string(K) + ")");
  SampledObstacles s;
  s.no = K > 0 ? static_cast<int>(obstacles[0].size()) : 0;
  for (int k = 0; k < K; ++k) {
    if (static_cast<int>(obstacles[k].size()) != s.no)
      throw py::value_error("obstacles[" + std::to_string(k) + "]: " + std::to_string(obstacles[k].size()) +
                            " obstacles, expected " + std::to_string(s.no) + " (as at the first sample)");
    for (int j = 0; j < s.no; ++j) {
      try {
        obstacles[k][j].validate("obstacles[" + std::to_string(k) + "][" + std::to_string(j) + "]");
      } catch (const std::invalid_argument& e) {
        throw py::value_error(e.what());
      }
    }
    s.all.insert(s.all.end(), obstacles[k].begin(), obstacles[k].end());
  }
  return s;
}

template <class Model>
py::dict judge(const mcbf::Scenario& scenario, const Eigen::VectorXd& t, const RowMatrix& x,
               const SampledObstacles& obstacles) {
  constexpr int nx = Model::kNx;
  using State = typename Model::State;
  const int K = static_cast<int>(t.size());
  if (x.rows() != K || x.cols() != nx)
    throw py::value_error("x: expected shape (" + std::to_string(K) + ", " + std::to_string(nx) + "), got (" +
                          std::to_string(x.rows()) + ", " + std::to_string(x.cols()) + ")");
  const int no = obstacles.no;
  if (no > mcbf::kObstacleCapacity)
    throw py::value_error("obstacles: " + std::to_string(no) + " obstacles, more than the capacity " +
                          std::to_string(mcbf::kObstacleCapacity));
  if (!x.allFinite()) throw py::value_error("x: expected finite numbers");

  const Model model = mcbf::ScenarioModel<Model>::make(scenario);
  const mcbf::Reference<Model> reference(model, mcbf::reference_config(scenario), scenario.source + ": reference");
  mcbf::JudgedTrajectory judged;
  const Model truth = mcbf::ScenarioModel<Model>::make_plant(scenario);  // the vehicle driven: [plant]'s
  mcbf::TrajectoryJudge<Model> judge(scenario, model, reference, K, no, judged, &truth);
  {
    py::gil_scoped_release release;
    for (int k = 0; k < K; ++k) {
      const State xk = x.row(k).transpose();
      judge.record(k, t[k], xk, mcbf::ObstacleView{obstacles.all.data() + static_cast<std::ptrdiff_t>(k) * no, no});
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
        const int K = static_cast<int>(tv.size());
        SampledObstacles sampled;
        if (py::isinstance<py::list>(obstacles) && py::len(obstacles) > 0 &&
            py::isinstance<py::list>(obstacles[py::int_(0)]) &&
            (py::len(obstacles[py::int_(0)]) == 0 ||
             py::isinstance<mcbf::Obstacle>(obstacles[py::int_(0)][py::int_(0)]))) {
          sampled = shapes_of(py::cast<std::vector<std::vector<mcbf::Obstacle>>>(obstacles), K);
        } else {
          auto ob = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obstacles);
          if (!ob) throw py::value_error("obstacles: expected an array of shape (K, no, 5) or K lists of Obstacles");
          sampled = discs_of(ob, K);
        }
        if (model == mcbf::ModelKind::kMsttr) return judge<mcbf::Msttr>(scenario, tv, xr, sampled);
        return judge<mcbf::Ssttr>(scenario, tv, xr, sampled);
      },
      py::arg("scenario"), py::arg("model"), py::arg("t"), py::arg("x"), py::arg("obstacles"),
      "Judges a recorded trajectory as the simulator judges its own: t (K,) [s], x (K, nx), obstacles\n"
      "(K, no, 5) [x, y, radius, vx, vy] at each t (discs), or K lists of no Obstacles (any shape). Returns a dict "
      "with the Run's judged fields (x_ref,\n"
      "poses, barrier, barrier_names, clearance, clearance_per_obstacle, obstacles, reference_path, ...).");
}
