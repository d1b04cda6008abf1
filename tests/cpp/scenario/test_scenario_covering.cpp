// resolve_covering: one resolution of a scenario's covering, for a file and for a scenario built or
// edited in code (the kind set in code takes effect), every box of the vehicle proved covered; and the
// controller built from such a scenario refuses a covering that leaves a box out.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mcbf/controller.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace mcbf {
namespace {

/// A semi-trailer built in code, as an embedder does (no file): its own boxes, no points.
Scenario semi() {
  Scenario s;
  s.name = "semi in code";
  s.source = "<code>";
  s.vehicle.l1 = 3.8;
  s.vehicle.l2 = 8.0;
  s.vehicle.tractor = Footprint{4.8, 1.2, 2.5};
  s.vehicle.trailer = Footprint{9.2, 2.8, 2.5};
  s.reference.segments = {PathSegmentSpec{70.0, 0.0, 0.0}};
  return s;
}

std::string refusal(const Scenario& s) {
  try {
    resolve_covering(s);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Covering, DefaultCoversTheVehiclesOwnBoxes) {
  const Scenario s = semi();
  EXPECT_EQ(s.safety.covering.kind, CoveringKind::kFootprint);
  const std::vector<BarrierPointSpec> points = resolve_covering(s);
  EXPECT_FALSE(uncovered_point(s.vehicle.tractor, body_discs(points, Body::kTractor)));
  EXPECT_FALSE(uncovered_point(s.vehicle.trailer, body_discs(points, Body::kTrailer)));
  // 5 + 9 discs: 14 of the filter's 16 points.
  EXPECT_EQ(body_discs(points, Body::kTractor).size(), 5u);
  EXPECT_EQ(body_discs(points, Body::kTrailer).size(), 9u);
}

TEST(Covering, KindSetInCodeTakesEffect) {
  Scenario s = semi();
  s.safety.covering.tractor_discs = 2;
  s.safety.covering.trailer_discs = 3;
  const std::vector<BarrierPointSpec> few = resolve_covering(s);
  EXPECT_EQ(few.size(), 5u);
  EXPECT_FALSE(uncovered_point(s.vehicle.trailer, body_discs(few, Body::kTrailer)));
  // The paper's discs: refused for this truck, naming the body, its box and the corner.
  s.safety.covering.kind = CoveringKind::kPaper;
  const std::string paper = refusal(s);
  EXPECT_EQ(paper.rfind("<code>: safety.covering = \"paper\": the tractor's box (4.8 m ahead, 1.2 m behind, 2.5 m "
                        "wide) is not covered: the front-left corner (4.800, 1.250)",
                        0),
            0u)
      << paper;
  // Points given in code are used only as points, and must cover too.
  s.safety.covering.kind = CoveringKind::kPoints;
  s.safety.points = {{Body::kTractor, 1.8, 3.3}, {Body::kTrailer, 3.2, 6.5}};
  EXPECT_EQ(refusal(s), "");
  s.safety.points[1].clearance = 6.0;
  EXPECT_NE(refusal(s).find("safety.points: the trailer's box (9.2 m ahead, 2.8 m behind, 2.5 m wide) is not covered"),
            std::string::npos)
      << refusal(s);
  // Points beside another kind are a contradiction, not ignored in silence.
  s.safety.covering.kind = CoveringKind::kFootprint;
  EXPECT_NE(refusal(s).find("safety.points: 2 points given with safety.covering.kind = footprint"), std::string::npos)
      << refusal(s);
  EXPECT_THROW(ecbf_covering(s), ScenarioError);  // the ECBF's own disc does not hide the contradiction
}

TEST(Covering, PlantAndDeclaredBoxesAreCoveredToo) {
  Scenario s = semi();
  s.plant.trailer = Footprint{9.6, 3.0, 2.6};  // the real trailer is a little larger
  s.safety.uncertainty.footprint = 0.1;
  const std::vector<BarrierPointSpec> points = resolve_covering(s);
  for (const CoveredBox& box : boxes_to_cover(s))
    EXPECT_FALSE(uncovered_point(box.box, body_discs(points, box.body))) << box.name;
  EXPECT_EQ(boxes_to_cover(s).size(), 3u);  // two grown boxes and the plant's trailer
  const Footprint trailer = covering_box(s, Body::kTrailer);
  EXPECT_EQ(trailer.ahead, 9.6);
  EXPECT_EQ(trailer.behind, 3.0);
  EXPECT_EQ(trailer.width, 2.7);  // the controller's box grown by 0.1 m on each side
  // Given points that hold the controller's trailer but not the plant's: refused, naming the plant's.
  s.safety.uncertainty.footprint = 0.0;
  s.safety.covering.kind = CoveringKind::kPoints;
  s.safety.points = {{Body::kTractor, 1.8, 3.3}, {Body::kTrailer, 3.2, 6.5}};
  EXPECT_NE(refusal(s).find("[plant]'s trailer box (9.6 m ahead, 3 m behind, 2.6 m wide) is not covered"),
            std::string::npos)
      << refusal(s);
}

TEST(Covering, ControllerBuiltInCodeUsesAndChecksTheCovering) {
  Scenario s = semi();
  const Controller<Msttr> controller(s);
  const SafetyFilterConfig& c = controller.filter().config();
  ASSERT_EQ(c.points.size(), 14u);
  EXPECT_FALSE(uncovered_point(s.vehicle.tractor, body_discs(c.points, Body::kTractor)));
  s.safety.covering.kind = CoveringKind::kPaper;
  try {
    const Controller<Msttr> paper(s);
    FAIL() << "the paper's discs were accepted for boxes they leave out";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("the tractor's box (4.8 m ahead"), std::string::npos) << e.what();
  }
  // The ECBF keeps one disc about the tractor's rear axle holding its box, and no trailer barrier.
  s.safety.covering.kind = CoveringKind::kFootprint;
  const Controller<Ssttr> ecbf(s, SafetyScheme::kEcbf);
  ASSERT_EQ(ecbf.filter().config().points.size(), 1u);
  EXPECT_FALSE(ecbf.filter().config().protected_bodies[static_cast<int>(Body::kTrailer)]);
  EXPECT_FALSE(uncovered_point(s.vehicle.tractor, {{0.0, ecbf.filter().config().points[0].clearance}}));
  EXPECT_NE(covering_summary(s, SafetyScheme::kEcbf).find("trailer unprotected"), std::string::npos);
  EXPECT_EQ(covering_summary(s, SafetyScheme::kMultiCbf)
                .rfind("covering footprint (each body's own box): tractor 5 discs of rho ", 0),
            0u)
      << covering_summary(s, SafetyScheme::kMultiCbf);
}

}  // namespace
}  // namespace mcbf
