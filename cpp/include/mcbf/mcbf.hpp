#pragma once
// mcbf: the whole library in one include (the LCM layer, mcbf/lcm/*.hpp, needs liblcm: include it
// on its own and link mcbf::lcm). Each folder is one layer; a header includes only layers below its own:
//   model/     the vehicle: bodies and footprints, the MSTTR and SSTTR models, obstacles, exact
//              clearances, RK4, linearisation
//   ad/        automatic differentiation (Taylor series, dual numbers) for Lie derivatives
//   qp/        the dense QP solver (Goldfarb–Idnani) with its problem and factorisation
//   cbf/       barrier functions, gains, the safety filter, the fail-safe input
//   tracking/  path, speed profile, reference, LTV-MPC
//   scenario/  scenario files: data, where the shipped ones are, the configurations they give
//   controller.hpp  reference + MPC + safety filter, one step()
//   sim/       the in-process simulator
#include "mcbf/version.hpp"

#include "mcbf/model/body.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/linearize.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/model/ssttr.hpp"

#include "mcbf/ad/dual.hpp"
#include "mcbf/ad/taylor.hpp"

#include "mcbf/qp/solver.hpp"

#include "mcbf/cbf/barrier.hpp"
#include "mcbf/cbf/config.hpp"
#include "mcbf/cbf/degree_gains.hpp"
#include "mcbf/cbf/fail_safe.hpp"
#include "mcbf/cbf/gains.hpp"
#include "mcbf/cbf/result.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/cbf/uncertainty.hpp"

#include "mcbf/tracking/detour.hpp"
#include "mcbf/tracking/mpc.hpp"
#include "mcbf/tracking/path.hpp"
#include "mcbf/tracking/progress.hpp"
#include "mcbf/tracking/reference.hpp"
#include "mcbf/tracking/rollout.hpp"
#include "mcbf/tracking/speed_profile.hpp"

#include "mcbf/scenario/config.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/scenario/search.hpp"

#include "mcbf/controller.hpp"
#include "mcbf/controller/blockage.hpp"
#include "mcbf/controller/command_guard.hpp"
#include "mcbf/controller/command_history.hpp"
#include "mcbf/controller/consistency.hpp"
#include "mcbf/realtime.hpp"

#include "mcbf/sim/actuation.hpp"
#include "mcbf/sim/sensing.hpp"
#include "mcbf/sim/simulator.hpp"
