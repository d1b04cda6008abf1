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

}  // namespace mcbf::bindings
