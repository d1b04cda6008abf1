#pragma once
// The controller (reference + LTV-MPC + multi-CBF safety filter, one step() per period) and what its
// step returns. Its parts are in controller/: command.hpp, blockage.hpp, consistency.hpp,
// command_history.hpp, lookahead.hpp and latest_slot.hpp.
#include "mcbf/controller/controller.hpp"
