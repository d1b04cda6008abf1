#pragma once
// Checked conversions at the Python boundary: a wrong shape or a non-finite value raises
// ValueError naming the argument, the expected shape and what was given.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "mcbf/model/obstacle.hpp"

namespace mcbf::bindings {

namespace py = pybind11;

inline std::string shape_of(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  s << ")";
  return s.str();
}

/// A fixed-size vector from any array-like of shape (N,); every entry must be finite unless
/// allow_nonfinite (used for bounds, where ±inf means "unbounded").
template <int N>
Eigen::Matrix<double, N, 1> vector_arg(const py::handle& obj, const char* name, bool allow_nonfinite = false) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (...) {
  }
  if (!a) throw py::value_error(std::string(name) + ": expected an array of " + std::to_string(N) + " numbers");
  if (a.ndim() != 1 || a.shape(0) != N)
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(N) + ",), got " + shape_of(a));
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    v[i] = a.at(i);
    if (!allow_nonfinite && !std::isfinite(v[i])) {
      std::ostringstream s;
      s << name << "[" << i << "] = " << v[i] << ": expected a finite number";
      throw py::value_error(s.str());
    }
  }
  return v;
}

/// A dynamic matrix of shape (rows, cols) (rows < 0 or cols < 0: any), all finite.
inline Eigen::MatrixXd matrix_arg(const py::handle& obj, const char* name, int rows = -1, int cols = -1) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::value_error(std::string(name) + ": expected a 2-D array of numbers");
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols)) {
    std::ostringstream s;
    s << name << ": expected shape (" << (rows >= 0 ? std::to_string(rows) : std::string("n")) << ", "
      << (cols >= 0 ? std::to_string(cols) : std::string("m")) << "), got " << shape_of(a);
    throw py::value_error(s.str());
  }
  Eigen::MatrixXd m(a.shape(0), a.shape(1));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < a.shape(1); ++j) {
      m(i, j) = a.at(i, j);
      if (!std::isfinite(m(i, j))) {
        std::ostringstream s;
        s << name << "[" << i << ", " << j << "] = " << m(i, j) << ": expected a finite number";
        throw py::value_error(s.str());
      }
    }
  return m;
}

/// Obstacles from None, a sequence of mcbf.Obstacle or of rows [x, y, radius] / [x, y, radius, vx, vy],
/// or an array of shape (n, 3) [x, y, radius] or (n, 5) [x, y, radius, vx, vy]. Every value checked; more than
/// `capacity` is refused (never dropped silently), naming `owner` ("the filter", "the controller") in the message.
/// validate = false converts without the finiteness, radius and capacity checks: the list goes to the
/// C++ object as a vehicle's perception would hand it over, to be judged there (statuses).
inline std::vector<Obstacle> obstacles_arg(const py::handle& obj, int capacity, const char* owner,
                                           bool validate = true) {
  std::vector<Obstacle> out;
  if (obj.is_none()) return out;
  auto check = [&](const Obstacle& o, std::size_t k) {
    try {
      o.validate("obstacles[" + std::to_string(k) + "]");
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  };
  if (py::isinstance<py::array>(obj)) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a || !(a.ndim() == 2 && (a.shape(1) == 3 || a.shape(1) == 5)) && !(a.ndim() == 2 && a.shape(0) == 0))
      throw py::value_error(
          "obstacles: expected an array of shape (n, 3) [x, y, radius] or (n, 5) [x, y, radius, vx, vy], got " +
          shape_of(a));
    for (py::ssize_t k = 0; k < a.shape(0); ++k) {
      Obstacle o{a.at(k, 0), a.at(k, 1), a.at(k, 2), 0.0, 0.0};
      if (a.shape(1) == 5) {
        o.vx = a.at(k, 3);
        o.vy = a.at(k, 4);
      }
      out.push_back(o);
    }
  } else {
    for (const py::handle item : obj) {
      if (py::isinstance<Obstacle>(item)) {
        out.push_back(item.cast<Obstacle>());
        continue;
      }
      // A row [x, y, radius] or [x, y, radius, vx, vy], as a list, tuple or 1-D array.
      const std::string where = "obstacles[" + std::to_string(out.size()) + "]";
      const bool sequence = py::isinstance<py::sequence>(item) && !py::isinstance<py::str>(item);
      const py::ssize_t n = sequence ? py::len(item) : -1;
      if (n != 3 && n != 5)
        throw py::value_error(where +
                              ": expected an mcbf.Obstacle or [x, y, radius] / [x, y, radius, vx, vy] (or pass "
                              "an array of shape (n, 3) or (n, 5))");
      double v[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
      const py::sequence row = py::reinterpret_borrow<py::sequence>(item);
      for (py::ssize_t i = 0; i < n; ++i) {
        try {
          v[i] = row[i].cast<double>();
        } catch (const py::cast_error&) {
          throw py::value_error(where + "[" + std::to_string(i) + "] = " + py::repr(row[i]).cast<std::string>() +
                                ": expected a number");
        }
      }
      out.push_back(Obstacle{v[0], v[1], v[2], v[3], v[4]});
    }
  }
  if (!validate) return out;
  for (std::size_t k = 0; k < out.size(); ++k) check(out[k], k);
  if (out.size() > static_cast<std::size_t>(capacity))
    throw py::value_error("obstacles: " + std::to_string(out.size()) + " given, " + owner + "'s capacity is " +
                          std::to_string(capacity) + " (none are dropped silently: thin the list, e.g. by distance)");
  return out;
}

}  // namespace mcbf::bindings
