#pragma once
// mcbf's QP solver, for the MPC and the safety filter: include this header.
//   qp/problem.hpp         QpProblem, QpSettings, QpStatus, QpSide, QpActiveConstraint
//   qp/factorization.hpp   QpFactorization (reuse the Cholesky factor of a constant H)
//   qp/goldfarb_idnani.hpp QpSolver (the Goldfarb–Idnani dual active-set method)

#include "mcbf/qp/factorization.hpp"
#include "mcbf/qp/goldfarb_idnani.hpp"
#include "mcbf/qp/problem.hpp"
