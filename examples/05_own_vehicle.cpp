// 05 — your own vehicle, built in code: a semi-trailer's boxes and nothing else about its shape. The
// default covering covers both boxes with discs (proved, not sampled); a footprint covering with disc
// counts set in code does too; the paper's discs, which leave the boxes out, are refused naming the
// corner. Then the truck drives straight at a closed wall and stops short of it without contact.
// Twin: 05_own_vehicle.py.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <mcbf/mcbf.hpp>

namespace {

/// A 6 m x 2.5 m tractor (l1 = 3.8 m) and a 12 m x 2.5 m semi-trailer (l2 = 8 m) on a 70 m straight
/// at 4 m/s, into a wall of touching discs of 1 m across the road at x = 35 m (no way round).
mcbf::Scenario own_truck() {
  mcbf::Scenario s;
  s.name = "own truck";
  s.source = "05_own_vehicle";
  s.vehicle.l1 = 3.8;
  s.vehicle.l2 = 8.0;
  s.vehicle.tractor = mcbf::Footprint{4.8, 1.2, 2.5};  // ahead of / behind the rear axle, width [m]
  s.vehicle.trailer = mcbf::Footprint{9.2, 2.8, 2.5};
  s.reference.segments = {mcbf::PathSegmentSpec{70.0, 0.0, 0.0}};
  s.simulation.duration = 30.0;
  for (int k = -11; k <= 11; ++k) s.obstacles.push_back(mcbf::Obstacle{35.0, 2.0 * k, 1.0});
  return s;
}

/// Whether the points cover each body's box (the exact proof of mcbf/model/covering.hpp).
bool covers(const mcbf::Scenario& s, const std::vector<mcbf::BarrierPointSpec>& points) {
  for (const mcbf::CoveredBox& box : mcbf::boxes_to_cover(s)) {
    std::vector<mcbf::AxisDisc> discs;
    for (const mcbf::BarrierPointSpec& p : points)
      if (p.body == box.body) discs.push_back({p.offset, p.clearance});
    if (mcbf::uncovered_point(box.box, discs)) return false;
  }
  return true;
}

}  // namespace

int main() try {
  mcbf::Scenario truck = own_truck();
  // The default: each body's own box, covered.
  const bool default_covers = covers(truck, mcbf::resolve_covering(truck));
  std::printf("%s\n", mcbf::covering_summary(truck, truck.safety.scheme).c_str());

  // A footprint covering with its disc counts set in code takes effect, and covers too.
  mcbf::Scenario fewer = truck;
  fewer.safety.covering.tractor_discs = 3;
  fewer.safety.covering.trailer_discs = 6;
  const std::vector<mcbf::BarrierPointSpec> points = mcbf::resolve_covering(fewer);
  const bool fewer_covers = covers(fewer, points) && points.size() == 9;
  std::printf("%s\n", mcbf::covering_summary(fewer, fewer.safety.scheme).c_str());

  // The paper's discs (3.6 m and 2 m about the rear axles) leave these boxes out: refused.
  bool paper_refused = false;
  try {
    mcbf::Scenario paper = truck;
    paper.safety.covering.kind = mcbf::CoveringKind::kPaper;
    const mcbf::Controller<mcbf::Msttr> controller(paper);
  } catch (const mcbf::ScenarioError& e) {
    std::printf("refused: %s\n", e.what());
    paper_refused = std::string(e.what()).find("the front-left corner") != std::string::npos;
  }

  // Straight at the wall: the filter holds every box out of it, and the controller says blocked.
  const mcbf::SimulationLog run = mcbf::simulate<mcbf::Msttr>(truck, truck.safety.scheme);
  const double tractor = run.clearance.col(0).minCoeff(), trailer = run.clearance.col(1).minCoeff();
  const bool blocked = run.blocked[run.blocked.size() - 1] == 1;
  std::printf("at the wall: closest approach tractor %.2f m, trailer %.2f m; %s\n", tractor, trailer,
              blocked ? "blocked" : "not blocked");

  const bool ok = default_covers && fewer_covers && paper_refused && tractor > 0.0 && trailer > 0.0 && blocked;
  if (!ok) {
    std::fprintf(stderr, "05_own_vehicle: unexpected result\n");
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "05_own_vehicle: %s\n", e.what());
  return 2;
}
