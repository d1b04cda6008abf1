#pragma once
// mcbf's QP solver, for the MPC and the safety filter: include this header.
//   qp_problem.hpp        QpProblem, QpSettings, QpStatus, QpSide, QpActiveConstraint
//   qp_factorization.hpp  QpFactorization (reuse the Cholesky factor of a constant H)
//   qp_goldfarb_idnani.hpp QpSolver (the Goldfarb–Idnani dual active-set method)

#include "mcbf/qp_factorization.hpp"
#include "mcbf/qp_goldfarb_idnani.hpp"
#include "mcbf/qp_problem.hpp"
