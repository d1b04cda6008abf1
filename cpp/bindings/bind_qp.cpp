// Python binding of the QP solver: mcbf._core.solve_qp, QpSolver, QpResult, QpStatus,
// benchmark_qp (timing in C++ with a steady clock, so Python overhead is not measured).
//
// Sizes are dispatched at run time to a few fixed instantiations (the smallest that fits), up
// to 32 variables and 128 rows; larger problems raise ValueError. Non-finite data is passed
// through so the solver's kInvalidInput path is reachable from Python; wrong shapes raise.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "mcbf/qp/solver.hpp"
#include "registry.hpp"

namespace py = pybind11;

namespace {

constexpr int kBindMaxVars = 32;
constexpr int kBindMaxRows = 128;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Plain-data result of one solve, copied out of the C++ solver.
struct QpResult {
  mcbf::QpStatus status = mcbf::QpStatus::kInvalidInput;
  py::array_t<double> x;
  double objective = 0.0;
  int iterations = 0;
  py::array_t<double> y_bounds, y_rows;
  py::array_t<int> bound_sides, row_sides;
  std::vector<std::tuple<std::string, int, int>> active_set;
  std::tuple<std::string, int, int> blocking{"", -1, 0};
};

/// A QP read from numpy: shapes checked here, values checked by the solver.
struct PyProblem {
  int n = 0, m = 0;
  Array H, g, lb, ub, C, l, u;
  bool has_lb = false, has_ub = false, has_l = false, has_u = false;  // None: unbounded
};

std::string shape_string(const Array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

Array as_array(const py::handle& obj, const char* name) {
  Array a = Array::ensure(obj);
  if (!a) throw py::value_error(std::string(name) + ": expected an array of numbers");
  return a;
}

void expect_vector(const Array& a, const char* name, py::ssize_t n) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(n) + ",), got " + shape_string(a));
}

PyProblem read_problem(const py::object& H, const py::object& g, const py::object& lb, const py::object& ub,
                       const py::object& C, const py::object& l, const py::object& u) {
  PyProblem p;
  p.H = as_array(H, "H");
  if (p.H.ndim() != 2 || p.H.shape(0) != p.H.shape(1) || p.H.shape(0) < 1)
    throw py::value_error("H: expected a square (n, n) array with n >= 1, got " + shape_string(p.H));
  if (p.H.shape(0) > kBindMaxVars)
    throw py::value_error("H: n = " + std::to_string(p.H.shape(0)) + " variables, the binding supports at most " +
                          std::to_string(kBindMaxVars));
  p.n = static_cast<int>(p.H.shape(0));
  p.g = as_array(g, "g");
  expect_vector(p.g, "g", p.n);
  if ((p.has_lb = !lb.is_none())) expect_vector(p.lb = as_array(lb, "lb"), "lb", p.n);
  if ((p.has_ub = !ub.is_none())) expect_vector(p.ub = as_array(ub, "ub"), "ub", p.n);
  if (!C.is_none()) {
    p.C = as_array(C, "C");
    if (p.C.ndim() != 2 || p.C.shape(1) != p.n)
      throw py::value_error("C: expected shape (m, " + std::to_string(p.n) + "), got " + shape_string(p.C));
    if (p.C.shape(0) > kBindMaxRows)
      throw py::value_error("C: m = " + std::to_string(p.C.shape(0)) + " rows, the binding supports at most " +
                            std::to_string(kBindMaxRows));
    p.m = static_cast<int>(p.C.shape(0));
  }
  if (!l.is_none()) {
    if (C.is_none()) throw py::value_error("l: given without C");
    expect_vector(p.l = as_array(l, "l"), "l", p.m);
    p.has_l = true;
  }
  if (!u.is_none()) {
    if (C.is_none()) throw py::value_error("u: given without C");
    expect_vector(p.u = as_array(u, "u"), "u", p.m);
    p.has_u = true;
  }
  return p;
}

template <int N, int M>
void fill(const PyProblem& src, mcbf::QpProblem<N, M>& dst) {
  dst.num_vars = src.n;
  dst.num_rows = src.m;
  auto H = src.H.unchecked<2>();
  auto g = src.g.unchecked<1>();
  for (int i = 0; i < src.n; ++i) {
    for (int j = 0; j < src.n; ++j) dst.H(i, j) = H(i, j);
    dst.g[i] = g(i);
    dst.lb[i] = src.has_lb ? src.lb.at(i) : -std::numeric_limits<double>::infinity();
    dst.ub[i] = src.has_ub ? src.ub.at(i) : std::numeric_limits<double>::infinity();
  }
  if (src.m > 0) {
    auto C = src.C.unchecked<2>();
    for (int j = 0; j < src.m; ++j) {
      for (int i = 0; i < src.n; ++i) dst.C(j, i) = C(j, i);
      dst.l[j] = src.has_l ? src.l.at(j) : -std::numeric_limits<double>::infinity();
      dst.u[j] = src.has_u ? src.u.at(j) : std::numeric_limits<double>::infinity();
    }
  }
}

const char* kind_name(mcbf::QpConstraintKind k) { return k == mcbf::QpConstraintKind::kBound ? "bound" : "row"; }

template <int N, int M>
QpResult result_of(const mcbf::QpSolver<N, M>& s, int n, int m) {
  QpResult r;
  r.status = s.status();
  r.objective = s.objective();
  r.iterations = s.iterations();
  r.x = py::array_t<double>(n);
  r.y_bounds = py::array_t<double>(n);
  r.bound_sides = py::array_t<int>(n);
  r.y_rows = py::array_t<double>(m);
  r.row_sides = py::array_t<int>(m);
  auto x = r.x.mutable_unchecked<1>();
  auto yb = r.y_bounds.mutable_unchecked<1>();
  auto bs = r.bound_sides.mutable_unchecked<1>();
  for (int i = 0; i < n; ++i) {
    x(i) = s.solution()[i];
    yb(i) = s.bound_multipliers()[i];
    bs(i) = static_cast<int>(s.bound_side(i));
  }
  auto yr = r.y_rows.mutable_unchecked<1>();
  auto rs = r.row_sides.mutable_unchecked<1>();
  for (int j = 0; j < m; ++j) {
    yr(j) = s.row_multipliers()[j];
    rs(j) = static_cast<int>(s.row_side(j));
  }
  if (s.status() == mcbf::QpStatus::kOptimal)
    for (int k = 0; k < s.num_active(); ++k) {
      const auto a = s.active(k);
      r.active_set.emplace_back(kind_name(a.kind), a.index, static_cast<int>(a.side));
    }
  const auto b = s.blocking_constraint();
  if (b.index >= 0) r.blocking = {kind_name(b.kind), b.index, static_cast<int>(b.side)};
  return r;
}

/// A persistent solver (keeps its warm-start active set between calls) at the binding's sizes.
class PySolver {
 public:
  explicit PySolver(const mcbf::QpSettings& settings)
      : solver_(std::make_unique<Solver>(settings)), problem_(std::make_unique<Problem>()) {}

  QpResult solve(const PyProblem& p) {
    *problem_ = Problem{};
    fill(p, *problem_);
    solver_->solve(*problem_);
    return result_of(*solver_, p.n, p.m);
  }
  void reset_warm_start() { solver_->reset_warm_start(); }

 private:
  using Solver = mcbf::QpSolver<kBindMaxVars, kBindMaxRows>;
  using Problem = mcbf::QpProblem<kBindMaxVars, kBindMaxRows>;
  std::unique_ptr<Solver> solver_;
  std::unique_ptr<Problem> problem_;
};

/// Times solve() over a sequence of problems (each `repeats` times in sequence, as a control
/// loop would meet them), in one fixed instantiation <N, M>.
template <int N, int M>
py::dict benchmark(const std::vector<PyProblem>& problems, int repeats, bool warm_start, bool reuse_factorization,
                   const mcbf::QpSettings& base) {
  using Problem = mcbf::QpProblem<N, M>;
  mcbf::QpSettings settings = base;
  settings.warm_start = warm_start;
  auto solver = std::make_unique<mcbf::QpSolver<N, M>>(settings);
  std::vector<Problem> qps(problems.size());
  std::vector<mcbf::QpFactorization<N>> factors(problems.size());
  for (size_t k = 0; k < problems.size(); ++k) {
    fill(problems[k], qps[k]);
    factors[k].compute(qps[k].H, qps[k].num_vars);
  }
  const size_t total = problems.size() * static_cast<size_t>(repeats);
  py::array_t<double> times(total);
  py::array_t<int> iterations(total);
  py::array_t<int> statuses(total);
  auto t = times.mutable_unchecked<1>();
  auto it = iterations.mutable_unchecked<1>();
  auto st = statuses.mutable_unchecked<1>();
  size_t out = 0;
  for (int rep = 0; rep < repeats; ++rep)
    for (size_t k = 0; k < qps.size(); ++k, ++out) {
      const auto start = std::chrono::steady_clock::now();
      const mcbf::QpStatus s = reuse_factorization ? solver->solve(qps[k], factors[k]) : solver->solve(qps[k]);
      const auto stop = std::chrono::steady_clock::now();
      t(out) = std::chrono::duration<double, std::micro>(stop - start).count();
      it(out) = solver->iterations();
      st(out) = static_cast<int>(s);
    }
  py::dict d;
  d["times_us"] = times;
  d["iterations"] = iterations;
  d["status"] = statuses;
  d["max_vars"] = N;
  d["max_rows"] = M;
  return d;
}

}  // namespace

MCBF_BINDING(20, qp) {
  py::enum_<mcbf::QpStatus>(m, "QpStatus", "Outcome of a QP solve")
      .value("OPTIMAL", mcbf::QpStatus::kOptimal)
      .value("INFEASIBLE", mcbf::QpStatus::kInfeasible)
      .value("ITERATION_LIMIT", mcbf::QpStatus::kIterationLimit)
      .value("NUMERICAL_FAILURE", mcbf::QpStatus::kNumericalFailure)
      .value("INVALID_INPUT", mcbf::QpStatus::kInvalidInput);

  py::class_<QpResult>(m, "QpResult",
                       "Result of a QP solve. Multipliers y satisfy H x + g + y_bounds + C^T y_rows = 0, "
                       "y >= 0 on an active upper side, y <= 0 on an active lower side. Sides: -1 lower, "
                       "0 inactive, 1 upper, 2 equality.")
      .def_readonly("status", &QpResult::status)
      .def_property_readonly("status_name", [](const QpResult& r) { return std::string(mcbf::to_string(r.status)); })
      .def_readonly("x", &QpResult::x)
      .def_readonly("objective", &QpResult::objective)
      .def_readonly("iterations", &QpResult::iterations)
      .def_readonly("y_bounds", &QpResult::y_bounds)
      .def_readonly("y_rows", &QpResult::y_rows)
      .def_readonly("bound_sides", &QpResult::bound_sides)
      .def_readonly("row_sides", &QpResult::row_sides)
      .def_readonly("active_set", &QpResult::active_set, "[(\"bound\"|\"row\", index, side)] of the working set")
      .def_readonly("blocking", &QpResult::blocking, "after INFEASIBLE: the constraint that could not be added")
      .def("__repr__", [](const QpResult& r) {
        return "QpResult(status=" + std::string(mcbf::to_string(r.status)) +
               ", objective=" + std::to_string(r.objective) + ", iterations=" + std::to_string(r.iterations) + ")";
      });

  auto settings_of = [](int max_iterations, double tolerance, bool warm_start) {
    mcbf::QpSettings s;
    s.max_iterations = max_iterations;
    s.tolerance = tolerance;
    s.warm_start = warm_start;
    return s;
  };

  m.def(
      "solve_qp",
      [settings_of](const py::object& H, const py::object& g, const py::object& lb, const py::object& ub,
                    const py::object& C, const py::object& l, const py::object& u, int max_iterations,
                    double tolerance) {
        const PyProblem p = read_problem(H, g, lb, ub, C, l, u);
        mcbf::QpSettings s;
        try {
          s = settings_of(max_iterations, tolerance, false);
          mcbf::QpSolver<1, 0> check(s);  // validates the settings (throws invalid_argument)
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
        PySolver solver(s);
        return solver.solve(p);
      },
      py::arg("H"), py::arg("g"), py::arg("lb") = py::none(), py::arg("ub") = py::none(), py::arg("C") = py::none(),
      py::arg("l") = py::none(), py::arg("u") = py::none(),
      py::arg("max_iterations") = mcbf::QpSettings{}.max_iterations,
      py::arg("tolerance") = mcbf::QpSettings{}.tolerance,
      "Solve min 1/2 x^T H x + g^T x s.t. lb <= x <= ub, l <= C x <= u (Goldfarb-Idnani, cold start).");

  py::class_<PySolver>(m, "QpSolver", "A persistent QP solver that warm-starts from its previous active set.")
      .def(py::init([settings_of](int max_iterations, double tolerance, bool warm_start) {
             try {
               return std::make_unique<PySolver>(settings_of(max_iterations, tolerance, warm_start));
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("max_iterations") = mcbf::QpSettings{}.max_iterations,
           py::arg("tolerance") = mcbf::QpSettings{}.tolerance, py::arg("warm_start") = true)
      .def(
          "solve",
          [](PySolver& s, const py::object& H, const py::object& g, const py::object& lb, const py::object& ub,
             const py::object& C, const py::object& l,
             const py::object& u) { return s.solve(read_problem(H, g, lb, ub, C, l, u)); },
          py::arg("H"), py::arg("g"), py::arg("lb") = py::none(), py::arg("ub") = py::none(), py::arg("C") = py::none(),
          py::arg("l") = py::none(), py::arg("u") = py::none())
      .def("reset_warm_start", &PySolver::reset_warm_start);

  m.def(
      "benchmark_qp",
      [settings_of](const py::list& problems, int repeats, bool warm_start, bool reuse_factorization,
                    int max_iterations, double tolerance) {
        if (repeats < 1) throw py::value_error("repeats: expected >= 1");
        std::vector<PyProblem> ps;
        int n = 0, m = 0;
        for (const auto& item : problems) {
          const py::dict d = py::reinterpret_borrow<py::dict>(item);
          auto get = [&](const char* k) { return d.contains(k) ? py::object(d[k]) : py::object(py::none()); };
          ps.push_back(read_problem(get("H"), get("g"), get("lb"), get("ub"), get("C"), get("l"), get("u")));
          n = std::max(n, ps.back().n);
          m = std::max(m, ps.back().m);
        }
        mcbf::QpSettings s;
        try {
          s = settings_of(max_iterations, tolerance, warm_start);
          mcbf::QpSolver<1, 0> check(s);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
        if (n <= 4 && m <= 24) return benchmark<4, 24>(ps, repeats, warm_start, reuse_factorization, s);
        if (n <= 16 && m <= 64) return benchmark<16, 64>(ps, repeats, warm_start, reuse_factorization, s);
        return benchmark<kBindMaxVars, kBindMaxRows>(ps, repeats, warm_start, reuse_factorization, s);
      },
      py::arg("problems"), py::arg("repeats") = 1, py::arg("warm_start") = false,
      py::arg("reuse_factorization") = false, py::arg("max_iterations") = mcbf::QpSettings{}.max_iterations,
      py::arg("tolerance") = mcbf::QpSettings{}.tolerance,
      "Time QpSolver::solve in C++ (steady clock) over a list of problems given as dicts with keys H, g, lb, ub, "
      "C, l, u. Returns a dict: times_us, iterations, status (arrays), max_vars, max_rows.");
}
