// The LCM wire checks (mcbf/lcm/wire.hpp) for Python's log reader: the same walk of the layout the
// C++ apps make before decoding, so that a message means the same thing to mcbf-controller and to
// `mcbf log`. Built when the package is built with LCM (liblcm-dev; MCBF_WITH_LCM).

#include <pybind11/pybind11.h>

#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "registry.hpp"

#ifdef MCBF_WITH_LCM
#include "mcbf/lcm/wire.hpp"

namespace py = pybind11;

namespace {

template <class Msg>
py::object problem_of(const std::string& bytes) {
  Msg msg;
  mcbf::lcm_io::RejectionDetail why;
  if (mcbf::lcm_io::decode(bytes.data(), static_cast<int>(bytes.size()), msg, &why)) return py::none();
  return py::str(why.text);
}

/// The obstacles of one message of type Msg, decoded and read as the daemon does (`read`: its
/// lcm_io reader); ValueError with the daemon's reason when it would refuse them.
template <class Msg, class Reader>
std::vector<mcbf::Obstacle> checked_obstacles(const py::bytes& data, Reader read) {
  const std::string bytes = data;
  Msg msg;
  mcbf::lcm_io::RejectionDetail why;
  if (!mcbf::lcm_io::decode(bytes.data(), static_cast<int>(bytes.size()), msg, &why))
    throw py::value_error(std::string("decode_failure: ") + why.text);
  std::vector<mcbf::Obstacle> out(static_cast<std::size_t>(std::max(msg.count, 0)));
  int n = 0;
  const mcbf::lcm_io::Rejection r = read(msg, out.data(), static_cast<int>(out.size()), n, &why);
  if (r != mcbf::lcm_io::Rejection::kNone)
    throw py::value_error(std::string(mcbf::lcm_io::to_string(r)) + ": " + why.text);
  out.resize(static_cast<std::size_t>(n));
  return out;
}

}  // namespace

MCBF_BINDING(70, lcm_wire) {
  m.def(
      "lcm_wire_problem",
      [](const std::string& type_name, py::bytes data) -> py::object {
        const std::string bytes = data;
        if (type_name == "state_t") return problem_of<mcbf::state_t>(bytes);
        if (type_name == "obstacles_t") return problem_of<mcbf::obstacles_t>(bytes);
        if (type_name == "obstacle_shapes_t") return problem_of<mcbf::obstacle_shapes_t>(bytes);
        if (type_name == "command_t") return problem_of<mcbf::command_t>(bytes);
        if (type_name == "diagnostics_t") return problem_of<mcbf::diagnostics_t>(bytes);
        if (type_name == "trajectory_t") return problem_of<mcbf::trajectory_t>(bytes);
        throw py::type_error("lcm_wire_problem: " + type_name + " is not an mcbf message type");
      },
      py::arg("type_name"), py::arg("data"),
      "None when `data` is exactly one well-formed message of the type (fingerprint, every count >= 0 and\n"
      "within the bytes, strings NUL-terminated UTF-8, nothing left over), else why not, naming the field\n"
      "and the byte: the check mcbf-controller and mcbf-plant make (mcbf::lcm_io::decode).");
  m.def(
      "lcm_obstacles",
      [](py::bytes data) { return checked_obstacles<mcbf::obstacles_t>(data, mcbf::lcm_io::read_obstacles); },
      py::arg("data"),
      "The discs of an obstacles_t message (its bytes as LCM delivers them), with their declared errors,\n"
      "checked as mcbf-controller checks them (mcbf::lcm_io::read_obstacles); raises ValueError with the\n"
      "daemon's reason and words (\"non_finite: x[2] = nan: expected a finite number\") when it would refuse them.");
  m.def(
      "lcm_obstacle_shapes",
      [](py::bytes data) {
        return checked_obstacles<mcbf::obstacle_shapes_t>(data, mcbf::lcm_io::read_obstacle_shapes);
      },
      py::arg("data"),
      "The obstacles of an obstacle_shapes_t message (its bytes as LCM delivers them), checked as\n"
      "mcbf-controller checks them (mcbf::lcm_io::read_obstacle_shapes); raises ValueError with the\n"
      "daemon's reason and words (\"invalid_shape: obstacles[1].vertices[2]: ...\") when it would refuse them.");
}
#endif
