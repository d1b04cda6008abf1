// Signed distance between a body's footprint and a disc: hand-computed cases (apart along an
// axis, diagonal from a corner, touching, centre inside), invariance under rigid motion, the
// corners, the per-state clearance and no allocation.

#include "allocation_counter.hpp"  // first: it replaces the global allocator for this executable

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "mcbf/model/geometry.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

using mcbf::Body;
using mcbf::Footprint;
using mcbf::Obstacle;
using mcbf::Point2;
using mcbf::Pose2;

// 4 m ahead, 1 m behind, 2 m wide: x in [−1, 4], y in [−1, 1] at the identity pose.
const Footprint kBox{4.0, 1.0, 2.0};
const Pose2<double> kIdentity{0.0, 0.0, 0.0};

double sd(const Pose2<double>& pose, double x, double y, double r = 0.0) {
  return mcbf::signed_distance(pose, kBox, Obstacle{x, y, r});
}

TEST(Geometry, HandComputedCases) {
  EXPECT_NEAR(sd(kIdentity, 7.0, 0.0), 3.0, 1e-15);                   // ahead of the front edge
  EXPECT_NEAR(sd(kIdentity, -3.5, 0.5), 2.5, 1e-15);                  // behind the rear edge
  EXPECT_NEAR(sd(kIdentity, 1.0, -4.0), 3.0, 1e-15);                  // beside, to the right
  EXPECT_NEAR(sd(kIdentity, 7.0, 5.0), 5.0, 1e-15);                   // diagonal from the front-left corner: 3-4-5
  EXPECT_NEAR(sd(kIdentity, 7.0, 5.0, 1.5), 3.5, 1e-15);              // minus the radius
  EXPECT_NEAR(sd(kIdentity, 0.0, 0.0), -1.0, 1e-15);                  // inside: nearest edges are the sides / rear
  EXPECT_NEAR(sd(kIdentity, 3.7, 0.1), -0.3, 1e-15);                  // inside, nearest the front edge
  EXPECT_NEAR(sd(kIdentity, 3.7, 0.1, 1.0), -1.3, 1e-15);             // centre inside: minus boundary distance minus r
  EXPECT_NEAR(sd(kIdentity, 4.0, 0.3), 0.0, 1e-15);                   // on the boundary
  EXPECT_NEAR(sd(kIdentity, 1.0, 3.0, 2.0), 0.0, 1e-15);              // disc touching the left side
  EXPECT_NEAR(sd(kIdentity, 4.0 + 3.0, 1.0 + 4.0, 5.0), 0.0, 1e-15);  // disc touching the corner
  EXPECT_NEAR(sd(kIdentity, 1.0, 1.5, 1.0), -0.5, 1e-15);             // overlapping, centre outside: −depth
}

TEST(Geometry, InvariantUnderRigidMotion) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0), angle(-M_PI, M_PI);
  for (int trial = 0; trial < 1000; ++trial) {
    const double px = u(rng), py = u(rng), r = std::abs(u(rng)) / 5;
    const double before = sd(kIdentity, px, py, r);
    const Pose2<double> pose{u(rng), u(rng), angle(rng)};
    const double c = std::cos(pose.heading), s = std::sin(pose.heading);
    const double after = sd(pose, pose.x + c * px - s * py, pose.y + s * px + c * py, r);
    ASSERT_NEAR(before, after, 1e-12);
  }
}

TEST(Geometry, CornersAreCounterClockwiseFromFrontLeft) {
  const Pose2<double> pose{1.0, 2.0, M_PI / 2};  // facing +y: front-left is towards −x
  const auto corners = mcbf::footprint_corners(pose, kBox);
  const double expected[4][2] = {{0.0, 6.0}, {0.0, 1.0}, {2.0, 1.0}, {2.0, 6.0}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(corners[i].x, expected[i][0], 1e-14) << i;
    EXPECT_NEAR(corners[i].y, expected[i][1], 1e-14) << i;
    // Every corner is on the boundary.
    EXPECT_NEAR(mcbf::signed_distance(pose, kBox, corners[i]), 0.0, 1e-14) << i;
  }
  double area2 = 0.0;  // shoelace: positive for counter-clockwise
  for (int i = 0; i < 4; ++i) area2 += corners[i].x * corners[(i + 1) % 4].y - corners[(i + 1) % 4].x * corners[i].y;
  EXPECT_NEAR(area2 / 2, 5.0 * 2.0, 1e-12);
}

TEST(Geometry, ClearanceUsesTheBodyPoseAndFootprint) {
  const mcbf::Msttr model;
  mcbf::Msttr::State x;
  x << 3.0, 4.0, 2.0, 0.0, 0.5, 0.3, 0.1, 0.0;
  const Obstacle ob{10.0, 9.0, 1.0};
  for (Body body : {Body::kTractor, Body::kTrailer}) {
    EXPECT_EQ(mcbf::clearance(model, x, body, ob),
              mcbf::signed_distance(model.pose(x, body), model.footprint(body), ob));
  }
  // The trailer's footprint reaches forward to 1 m behind the hitch: an obstacle at the hitch
  // point touches the trailer only through its radius.
  const auto hitch = Obstacle{3.0, 4.0, 1.0};
  EXPECT_NEAR(mcbf::clearance(model, x, Body::kTrailer, hitch), 0.0, 1e-12);

  const std::vector<Obstacle> obstacles = {ob, hitch, Obstacle{-20, -20, 1}};
  const mcbf::MinClearance m = mcbf::min_clearance(model, x, mcbf::ObstacleView{obstacles.data(), 3});
  EXPECT_EQ(m.obstacle, 1);
  EXPECT_EQ(m.body, Body::kTractor);  // the hitch is the tractor's reference point: inside it
  EXPECT_NEAR(m.distance, -1.0 - 1.0, 1e-12);
  const mcbf::MinClearance none = mcbf::min_clearance(model, x, mcbf::ObstacleView{});
  EXPECT_EQ(none.obstacle, -1);
  EXPECT_TRUE(std::isinf(none.distance));
  const std::vector<Obstacle> bad = {ob, Obstacle{std::nan(""), 0, 1}, hitch};
  EXPECT_TRUE(std::isnan(mcbf::min_clearance(model, x, mcbf::ObstacleView{bad.data(), 3}).distance));
}

TEST(Geometry, AllocatesNothing) {
  const mcbf::Msttr msttr;
  const mcbf::Ssttr ssttr;
  mcbf::Msttr::State xm = mcbf::Msttr::State::Zero();
  mcbf::Ssttr::State xs = mcbf::Ssttr::State::Zero();
  const Obstacle obstacles[2] = {{5, 1, 1}, {-4, 2, 0.5}};
  double sink = 0.0;
  mcbf::test::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) {
    sink += sd(Pose2<double>{0.1 * i, 0, 0.2}, 3, 1, 0.5);
    sink += mcbf::footprint_corners(kIdentity, kBox)[2].x;
    sink += mcbf::clearance(msttr, xm, Body::kTrailer, obstacles[0]);
    sink += mcbf::clearance(ssttr, xs, Body::kTractor, obstacles[1]);
    sink += mcbf::body_corners(ssttr, xs, Body::kTrailer)[0].y;
    sink += mcbf::min_clearance(msttr, xm, mcbf::ObstacleView{obstacles, 2}).distance;
  }
  const std::size_t n = counter.count();
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
