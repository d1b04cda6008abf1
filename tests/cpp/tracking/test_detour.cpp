// The detour planner's forward simulation (Rollout) and its decisions (DetourPlanner), on turn90's
// path with its barrier points. Checked independently of the planner's own bookkeeping:
// - a rollout is a trajectory of the model: each sample is the RK4 step of the one before under the
//   recorded input, and the inputs are within the model's bounds;
// - a detour found around a disc keeps every barrier point outside its safety distance plus the
//   margin (distances recomputed here from the body points), ends back on the path, and goes round;
// - a wall wider than every offset gives kNoDetour after at most 2·(4 + |offsets|) candidates, each
//   step within its budget; nothing allocates after construction;
// - a disc beside the path is passed by the least shift its safety distance needs (computed here
//   from the points' clearances, the speed term and the margin), or at most 1 m more; a conflict
//   that only the speed term makes is left to the filter (it slows down), not an obstruction;
// - a shallow gate before an obstruction does not rule out the detour around it (the detour keeps
//   to the path through the gate), a gate whose safety distances overlap is an obstruction itself,
//   and a detour around one obstruction is back on the path before the next, or goes round both
//   where there is no room in between.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "mcbf/cbf/config.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/tracking/detour.hpp"
#include "turn90_path.hpp"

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
  Planner() = default;
  explicit Planner(const ReferenceConfig& path) : ref(model, path) {}
  Msttr model;
  Reference<Msttr> ref{model, turn90()};
  // The paper's two discs: the detours below are planned round them.
  std::vector<ClearancePoint> points = clearance_points(paper_config(model), model, 4.0);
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
  const int total = 2 * (4 + static_cast<int>(p.settings.offsets.size()));
  EXPECT_LE(p.planner.num_candidate_offsets(), total);
  EXPECT_LE(p.planner.candidates_tried(), total);
  EXPECT_LE(steps, (total + p.settings.candidates_per_step - 1) / p.settings.candidates_per_step + 1);
}

/// A 100 m straight east from the origin (turn90's speed and vehicle), for obstacles placed by x.
struct StraightPlanner : Planner {
  StraightPlanner() : Planner(straight()) {}
  static ReferenceConfig straight() {
    ReferenceConfig c = turn90();
    c.segments = {PathSegment::make_line(100.0)};
    return c;
  }
};

TEST(DetourPlanner, ADiscBesideThePathIsPassedByAboutWhatItsSafetyDistanceNeeds) {
  for (const double lateral : {1.5, 2.0, -2.5}) {
    StraightPlanner p;
    const Obstacle disc{40.0, lateral, 1.0};
    // What the filter's barriers ask of a point passing the disc at the path's 4 m/s, plus the
    // planner's margin: the path shifted away by this much keeps every point out.
    double reach = 0.0;
    for (const ClearancePoint& c : p.points) {
      const double d = c.clearance + disc.radius + p.settings.margin;
      reach = std::max(reach, std::sqrt(d * d + c.speed_weight * 16.0));
    }
    const double need = reach - std::abs(lateral);
    ASSERT_GT(need, p.settings.trigger_depth) << "the disc must obstruct the path";
    const std::vector<Obstacle> obstacles{disc};
    const ObstacleView view{obstacles.data(), 1};
    ASSERT_EQ(p.planner.check(p.x, Msttr::Input::Zero(), p.here, view), DetourOutcome::kSearching);
    // Smallest first, the first the least shift away from the disc (the path's samples 0.05 s apart).
    const int n = p.planner.num_candidate_offsets();
    const double* c = p.planner.candidate_offsets();
    ASSERT_GE(n, 2);
    EXPECT_NEAR(std::abs(c[0]), need, 0.02) << "lateral " << lateral;
    EXPECT_LT(c[0] * lateral, 0.0) << "away from the disc first";
    for (int k = 1; k < n; ++k) EXPECT_GE(std::abs(c[k]), std::abs(c[k - 1]) - 1e-9);
    ASSERT_EQ(p.decide(obstacles), DetourOutcome::kDetour) << "lateral " << lateral;
    EXPECT_GE(std::abs(p.planner.chosen_offset()), need - 0.02);
    EXPECT_LE(std::abs(p.planner.chosen_offset()), need + 1.0);
  }
}

TEST(DetourPlanner, AConflictThatOnlyTheSpeedTermMakesIsTheFiltersNotAnObstruction) {
  const Msttr model;
  const Reference<Msttr> ref(model, StraightPlanner::straight());
  // Points with the filter's speed term (γ = 1 s²): at the path's 4 m/s a point keeps
  // sqrt((ρ + r + margin)² + 16) = 4.94 m from a 1 m disc's centre, at rest 2.9 m.
  const std::vector<ClearancePoint> points{{Body::kTractor, 0.0, 1.6, 1.0}, {Body::kTrailer, 0.0, 1.6, 1.0}};
  DetourPlanner<Msttr> planner(model, ref, points, DetourSettings{});
  const auto check = [&](const std::vector<Obstacle>& obstacles) {
    return planner.check(ref.state(0.0), Msttr::Input::Zero(), PathLocation{},
                         ObstacleView{obstacles.data(), static_cast<int>(obstacles.size())});
  };
  // 3 m beside the path: 1.9 m deep at speed, clear at rest; the filter slows and deflects.
  EXPECT_EQ(check({Obstacle{40.0, 3.0, 1.0}}), DetourOutcome::kClear);
  // The same either side (a 4 m gate): each clear at rest, so not squeezed either.
  EXPECT_EQ(check({Obstacle{40.0, 3.0, 1.0}, Obstacle{40.0, -3.0, 1.0}}), DetourOutcome::kClear);
  // 1.5 m beside: 1.4 m inside even at rest: an obstruction.
  EXPECT_EQ(check({Obstacle{40.0, 1.5, 1.0}}), DetourOutcome::kSearching);
  // ±2.5 m: each 0.4 m inside at rest (shallower than trigger_depth), together more than the two
  // margins: no gap at any speed, an obstruction.
  EXPECT_EQ(check({Obstacle{40.0, 2.5, 1.0}, Obstacle{40.0, -2.5, 1.0}}), DetourOutcome::kSearching);
}

TEST(DetourPlanner, AShallowGateBeforeAnObstructionDoesNotRuleOutTheDetourAroundIt) {
  // A gate at x = 15 whose safety distances (plus the margin) reach 0.15 m past the path on each
  // side: the filter squeezes the vehicle through it (the gap between the safety distances
  // themselves is 0.3 m wide), a detour could not; then a disc on the path at x = 45.
  StraightPlanner p;
  const double tractor = p.points.front().clearance, reach = tractor + 1.0 + p.settings.margin - 0.15;
  const std::vector<Obstacle> course{Obstacle{15.0, reach, 1.0}, Obstacle{15.0, -reach, 1.0}, Obstacle{45.0, 0.0, 1.0}};
  const ObstacleView view{course.data(), 3};
  ASSERT_EQ(p.planner.check(p.x, Msttr::Input::Zero(), p.here, view), DetourOutcome::kSearching);
  // The obstruction is the disc on the path (its stretch begins within its safety distance plus
  // margin of x = 45), not the gate.
  EXPECT_GT(p.planner.conflict_arc_length(), 45.0 - (tractor + 1.0 + p.settings.margin) - 1e-6);
  EXPECT_EQ(p.planner.conflict_obstacle(), 2);
  ASSERT_EQ(p.decide(course), DetourOutcome::kDetour);
  const RolloutSamples<Msttr>& d = p.planner.detour();
  expect_a_trajectory_of_the_model(p.model, d);
  double through_gate = 0.0, widest = 0.0, disc_margin = 1e9;
  for (int k = 0; k < d.count; ++k) {
    const double x = d.states[k][Msttr::kX1], y = d.states[k][Msttr::kY1];
    if (x > 10.0 && x < 20.0) through_gate = std::max(through_gate, std::abs(y));
    widest = std::max(widest, std::abs(y));
    for (const ClearancePoint& c : p.points) {
      const Point2<double> q = p.model.body_point<double>(d.states[k], c.body, c.offset);
      disc_margin = std::min(disc_margin, std::hypot(q.x - 45.0, q.y) - (c.clearance + 1.0));
    }
  }
  EXPECT_LT(through_gate, 0.15);                     // on the path through the gate: the offset begins after it
  EXPECT_GE(widest, 1.0 + tractor);                  // round the disc, not through it
  EXPECT_GE(disc_margin, p.settings.margin - 1e-9);  // clear of it by the margin
}

TEST(DetourPlanner, AGateWhoseSafetyDistancesOverlapObstructsThePath) {
  // The same gate 0.2 m narrower on each side: its safety distances overlap by 0.1 m, so the filter
  // cannot pass it either; the obstruction is the gate itself.
  StraightPlanner p;
  const double reach = p.points.front().clearance + 1.0 + p.settings.margin - 0.35;
  const std::vector<Obstacle> gate{Obstacle{15.0, reach, 1.0}, Obstacle{15.0, -reach, 1.0}};
  const ObstacleView view{gate.data(), 2};
  ASSERT_EQ(p.planner.check(p.x, Msttr::Input::Zero(), p.here, view), DetourOutcome::kSearching);
  EXPECT_LT(p.planner.conflict_arc_length(), 15.0);
  EXPECT_LT(p.planner.conflict_depth(), p.settings.trigger_depth);  // obstructed by the overlap, not the depth
}

TEST(DetourPlanner, AnObstructionFollowedByAnotherEndsItsDetourBeforeTheNext) {
  // Two discs on the path 70 m apart: the detour goes round the first and is back on the path
  // before the second's stretch begins (the second is planned for by a later check).
  StraightPlanner p;
  const double reach = p.points.front().clearance + 1.0 + p.settings.margin;
  const std::vector<Obstacle> two{Obstacle{20.0, 0.0, 1.0}, Obstacle{90.0, 0.0, 1.0}};
  ASSERT_EQ(p.decide(two), DetourOutcome::kDetour);
  const RolloutSamples<Msttr>& d = p.planner.detour();
  const double end_x = d.states[d.count - 1][Msttr::kX1];
  EXPECT_LE(end_x, 90.0 - reach);
  EXPECT_GT(end_x, 20.0 + reach);
  PathProgress<Msttr> progress(p.ref);
  EXPECT_LT(progress.locate(d.states[d.count - 1]).distance, 0.3);
}

TEST(DetourPlanner, AnObstructionTooCloseToTheNextForTheWayBackGoesRoundBoth) {
  // Two discs on the path 33 m apart: no room to get back onto the path in between, so one detour
  // goes round both, clear of each by its safety distance, and rejoins after the second.
  StraightPlanner p;
  const std::vector<Obstacle> two{Obstacle{25.0, 0.0, 1.0}, Obstacle{58.0, 0.0, 1.0}};
  ASSERT_EQ(p.decide(two), DetourOutcome::kDetour);
  const RolloutSamples<Msttr>& d = p.planner.detour();
  double closest = 1e9;
  for (int k = 0; k < d.count; ++k)
    for (const ClearancePoint& c : p.points)
      for (const Obstacle& o : two) {
        const Point2<double> q = p.model.body_point<double>(d.states[k], c.body, c.offset);
        closest = std::min(closest, std::hypot(q.x - o.x, q.y - o.y) - (c.clearance + o.radius));
      }
  EXPECT_GE(closest, 0.0);
  EXPECT_GT(d.states[d.count - 1][Msttr::kX1], 58.0);
}

}  // namespace
}  // namespace mcbf
