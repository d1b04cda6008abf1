// The detour planner's forward simulation (Rollout) and its decisions (DetourPlanner), on turn90's
// path with its barrier points. Checked independently of the planner's own bookkeeping:
// - a rollout is a trajectory of the model: each sample is the RK4 step of the one before under the
//   recorded input, and the inputs are within the model's bounds;
// - a detour found around a disc keeps every barrier point outside its safety distance plus the
//   margin (distances recomputed here from the body points), ends back on the path, and goes round;
// - a wall wider than every offset gives kNoDetour after at most 2·|offsets| candidates, each step
//   within its budget; nothing allocates after construction.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "turn90_path.hpp"
#include "mcbf/cbf/config.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/tracking/detour.hpp"

namespace mcbf {
namespace {

ReferenceConfig turn90() { return test::turn90_path(8.0); }

template <class Model>
void expect_a_trajectory_of_the_model(const Model& model, const RolloutSamples<Model>& r) {
  ASSERT_GE(r.count, 2);
  for (int k = 0; k + 1 < r.count; ++k) {
    typename Model::State next;
    ASSERT_EQ(rk4_step(model, r.states[k], r.inputs[k], r.dt, next), IntegrateStatus::kOk);
    EXPECT_LT((next - r.states[k + 1]).cwiseAbs().maxCoeff(), 1e-12) << "sample " << k;
    EXPECT_TRUE((r.inputs[k].cwiseAbs().array() <= model.input_max().array() + 1e-12).all()) << "sample " << k;
  }
}

TEST(Rollout, OnThePathFollowsItAsATrajectoryOfTheModel) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  Rollout<Msttr> rollout(model, ref);
  RolloutSamples<Msttr> samples(2000);
  const double s_end = 60.0;
  ASSERT_TRUE(rollout.run(ref.state(0.0), Msttr::Input::Zero(), LateralOffset{}, s_end, samples,
                          [](int, double, const Msttr::State&) { return true; }));
  EXPECT_GE(samples.path_s[samples.count - 1], s_end);
  expect_a_trajectory_of_the_model(model, samples);
  PathProgress<Msttr> progress(ref);
  double worst = 0.0;
  for (int k = 0; k < samples.count; ++k) worst = std::max(worst, progress.locate(samples.states[k]).distance);
  // Pure pursuit aims at a point `look` ahead on the path: on the arc of radius R it cuts the corner
  // by at most the sagitta of that chord, R - sqrt(R² - (look/2)²) (0.86 m at 4 m/s on R = 8 m).
  const RolloutSettings& r = rollout.settings();
  const double look = std::min(r.lookahead_min + r.lookahead_per_speed * 4.0, r.lookahead_max), R = 8.0;
  EXPECT_LT(worst, R - std::sqrt(R * R - 0.25 * look * look));
}

struct Planner {
  Msttr model;
  Reference<Msttr> ref{model, turn90()};
  std::vector<ClearancePoint> points = clearance_points(default_config(model));
  DetourSettings settings{};
  DetourPlanner<Msttr> planner{model, ref, points, settings};
  Msttr::State x = ref.state(0.0);
  PathLocation here{};

  /// check(), then candidates two at a time (the controller's budget) until it decides.
  DetourOutcome decide(const std::vector<Obstacle>& obstacles, int* steps = nullptr) {
    const ObstacleView view{obstacles.data(), static_cast<int>(obstacles.size())};
    DetourOutcome o = planner.check(x, Msttr::Input::Zero(), here, view);
    int n = 0;
    auto any = [](const Msttr::State&, ObstacleView) { return true; };
    while (o == DetourOutcome::kSearching && n < 100) {
      o = planner.try_candidates(x, Msttr::Input::Zero(), here, view, any, settings.candidates_per_step);
      ++n;
    }
    if (steps) *steps = n;
    return o;
  }
};

TEST(DetourPlanner, AClearPathNeedsNoDetour) {
  Planner p;
  EXPECT_EQ(p.decide({}), DetourOutcome::kClear);
  // A disc well beside the path (6 m from the axis, radius 1) does not obstruct it either.
  EXPECT_EQ(p.decide({Obstacle{20.0, 6.0, 1.0}}), DetourOutcome::kClear);
}

TEST(DetourPlanner, ADetourAroundADiscOnThePathIsClearAndRejoins) {
  Planner p;
  const std::vector<Obstacle> disc{Obstacle{22.0, 0.0, 1.0}};
  ASSERT_EQ(p.decide(disc), DetourOutcome::kDetour);
  const RolloutSamples<Msttr>& d = p.planner.detour();
  expect_a_trajectory_of_the_model(p.model, d);
  double closest_margin = 1e9, widest = 0.0;
  for (int k = 0; k < d.count; ++k) {
    for (const ClearancePoint& c : p.points) {
      const Point2<double> q = p.model.body_point<double>(d.states[k], c.body, c.offset);
      closest_margin = std::min(closest_margin, std::hypot(q.x - 22.0, q.y) - (c.clearance + 1.0));
    }
    if (d.states[k][Msttr::kX1] < 30.0) widest = std::max(widest, std::abs(d.states[k][Msttr::kY1]));  // the straight
    EXPECT_LE(std::abs(d.states[k][Msttr::kPsi]), p.model.params().limits.psi_max);
  }
  EXPECT_GE(closest_margin, p.settings.margin - 1e-9);
  EXPECT_GE(widest, 1.0 + p.points.front().clearance);  // it went round the disc, not through it
  EXPECT_NEAR(std::abs(p.planner.chosen_offset()), widest, 1.0);
  PathProgress<Msttr> progress(p.ref);
  EXPECT_LT(progress.locate(d.states[d.count - 1]).distance, 0.3);  // back on the path at its end
}

TEST(DetourPlanner, AWallWiderThanEveryOffsetHasNoDetourAndTheSearchIsBounded) {
  Planner p;
  std::vector<Obstacle> wall;
  for (int y = -16; y <= 16; y += 2) wall.push_back(Obstacle{25.0, double(y), 1.0});
  p.decide(wall);  // the first search sizes nothing: storage is the constructor's
  test::AllocationCounter counter;
  int steps = 0;
  EXPECT_EQ(p.decide(wall, &steps), DetourOutcome::kNoDetour);
  EXPECT_EQ(counter.count(), 0u);
  const int total = 2 * static_cast<int>(p.settings.offsets.size());
  EXPECT_LE(p.planner.candidates_tried(), total);
  EXPECT_LE(steps, (total + p.settings.candidates_per_step - 1) / p.settings.candidates_per_step + 1);
}

}  // namespace
}  // namespace mcbf
