#pragma once
// A judged trajectory (mcbf/sim/judge.hpp) as the dict of numpy arrays mcbf.run.Run is built from:
// one conversion for the simulator's log and for a trajectory judged from an LCM log.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "mcbf/sim/judge.hpp"

namespace mcbf::bindings {

inline pybind11::dict judged_dict(const JudgedTrajectory& j) {
  pybind11::dict d;
  d["model"] = j.model;
  d["state_names"] = j.state_names;
  d["input_names"] = j.input_names;
  d["barrier_names"] = j.barrier_names;
  d["num_obstacles"] = j.num_obstacles;
  d["t"] = j.t;
  d["x"] = j.x;
  d["x_ref"] = j.x_ref;
  d["path_progress"] = j.path_progress;
  d["path_distance"] = j.path_distance;
  d["path_length"] = j.path_length;
  d["path_end"] = std::vector<double>{j.path_end[0], j.path_end[1]};
  d["reference_speed"] = j.reference_speed;
  d["finish_distance"] = j.finish_distance;
  d["tractor_pose"] = j.tractor_pose;
  d["trailer_pose"] = j.trailer_pose;
  d["ref_tractor_pose"] = j.ref_tractor_pose;
  d["ref_trailer_pose"] = j.ref_trailer_pose;
  d["barrier"] = j.barrier;
  d["clearance"] = j.clearance;
  d["clearance_per_obstacle"] = j.clearance_per_obstacle;
  d["obstacles"] = j.obstacles;
  d["obstacle_heading"] = j.obstacle_heading;
  d["reference_path"] = j.reference_path;
  d["state_max"] = j.state_max;
  d["input_max"] = j.input_max;
  d["gain_warnings"] = j.gain_warnings;
  d["initial_inside_safety_distance"] = j.initial_inside_safety_distance;
  d["initial_in_level_sets"] = j.initial_in_level_sets;
  return d;
}

}  // namespace mcbf::bindings
