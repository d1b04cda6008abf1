#pragma once
// The barrier points of a scenario: its [safety] covering resolved against the vehicle's boxes and
// proved to cover every one of them. One resolution for the file parser, the Python API, a scenario
// built or edited in C++ (so that `safety.covering.kind` set in code takes effect) and the LCM apps:
// a contact while every barrier holds is a silent collision, so no covering that leaves any part of a
// box outside its body's discs is ever used (docs/covering.md).

#include <string>
#include <vector>

#include "mcbf/model/body.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace mcbf {

/// A box one body's barrier points must cover, and how a message names it.
struct CoveredBox {
  Body body = Body::kTractor;
  Footprint box{};
  std::string name;  ///< "the tractor's box", "[plant]'s trailer box", ...
};

/// The boxes the barrier points must cover, per body: the controller's ([vehicle]) grown by
/// safety.uncertainty.footprint, and the simulated vehicle's ([plant]) where the scenario declares one.
std::vector<CoveredBox> boxes_to_cover(const Scenario& s);

/// The smallest box about `body`'s reference point holding every box of boxes_to_cover(s) for it:
/// what the footprint covering covers.
Footprint covering_box(const Scenario& s, Body body);

/// The scenario's barrier points (safety.covering, with safety.points for kind kPoints), each box of
/// boxes_to_cover(s) proved inside its body's discs (model/covering.hpp: exact, no sampling). Throws
/// ScenarioError naming the source, the key, the box and the point of it that no disc contains; or a
/// covering that cannot be built (more discs than the filter holds, points given with another kind).
std::vector<BarrierPointSpec> resolve_covering(const Scenario& s);

/// The points of the paper's ECBF baseline (scheme "ecbf", the tractor only): with the footprint
/// covering one disc about the tractor's rear axle, the smallest holding its boxes plus the covering's
/// margin (the ECBF's barrier has relative degree 2 only there); otherwise the tractor's points of
/// resolve_covering(s). Proved to cover the tractor's boxes; the trailer has no barrier.
std::vector<BarrierPointSpec> ecbf_covering(const Scenario& s);

/// One line saying what keeps each body clear under `scheme`, for start-up messages and reports:
/// "covering footprint (the default): tractor 4 discs of ρ 1.347 m over its box (3.5 m ahead, 1 m
/// behind, 2 m wide), trailer 5 discs of ρ 1.341 m over its box (...)".
std::string covering_summary(const Scenario& s, SafetyScheme scheme);

}  // namespace mcbf
