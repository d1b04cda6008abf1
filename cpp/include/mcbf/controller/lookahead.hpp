#pragma once
// The look-ahead: the controller's detour planner (tracking/detour.hpp) on its side of a wait-free
// exchange with the control step. The step posts what it saw (a LookaheadRequest: time, state, place
// on the path, obstacles, whether it is blocked and which detour it drives); run() answers the latest
// request (LookaheadFindings: is the path obstructed, is there a detour, which detour to drive) and
// hands a detour it finds over in a DetourHandoff. Each of the three travels in a LatestSlot, so
// run() may be called on another thread than the step (the LCM daemon's planner thread), or right
// after it on the same thread (simulation, lock-step: deterministic), or inside it (detour.deferred =
// false): the step never waits for it, never locks and never allocates for it.
//
// The two sides share nothing else: the planner, its filter for the level-set check and its search
// state are the look-ahead's own; the model and the reference are read-only to both.
// Forgetting (a reset, a clock that went back, a vehicle lost): the step counts an epoch up, and the
// look-ahead, seeing a request of a new epoch, drops its search; findings of an old epoch are ignored.
// Detours are numbered (generation); the step drives the one the latest findings name, adopting it
// from the handoff when it is new, and drops the one it drives when the findings name another or none.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/controller/latest_slot.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/tracking/detour.hpp"
#include "mcbf/tracking/progress.hpp"
#include "mcbf/tracking/rollout.hpp"

namespace mcbf {

/// What the step saw when it last ran the MPC: what the look-ahead searches with.
template <class Model, int MaxObstacles>
struct LookaheadRequest {
  std::uint64_t seq = 0;    ///< counts the requests; 0: none yet
  std::uint32_t epoch = 0;  ///< the step's epoch (see the top of this file)
  double t = 0.0;
  typename Model::State x = Model::State::Zero();
  typename Model::Input u_last = Model::Input::Zero();  ///< the input applied last
  PathLocation place{};
  std::array<Obstacle, MaxObstacles> obstacles{};  ///< the first MaxObstacles (more: the filter uses the nearest)
  int num_obstacles = 0;
  bool blocked = false;         ///< the blockage monitor says blocked
  std::uint32_t adopted = 0;    ///< the generation of the last detour the step adopted (0: none)
  bool on_detour = false;       ///< ... and it still drives it
  int detour_cell = 0;          ///< where on it (the sample the locator found)
  double detour_elapsed = 0.0;  ///< seconds since it began [s]
};

/// The look-ahead's answer to one request.
struct LookaheadFindings {
  std::uint64_t answered = 0;  ///< the request's seq
  std::uint32_t epoch = 0;
  bool path_obstructed = false;  ///< the last check found the path obstructed
  bool no_detour = false;        ///< ... and no detour around it passed the check
  std::uint32_t drive = 0;       ///< the detour the step should drive (0: none; drop the one it drives)
  long samples = 0;              ///< samples this answer examined (its cost)
};

/// A detour found, for the step to adopt.
template <class Model>
struct DetourHandoff {
  std::uint32_t generation = 0;
  double offset = 0.0;   ///< its lateral offset [m] (positive: left of the path)
  double start_t = 0.0;  ///< the request's time it was planned from [s]
  RolloutSamples<Model> samples;
  explicit DetourHandoff(int capacity = 0) : samples(capacity) {}
};

/// The count samples of `from` into `to`, which has the capacity (no allocation).
template <class Model>
void copy_samples(const RolloutSamples<Model>& from, RolloutSamples<Model>& to) {
  const int n = std::min(from.count, to.capacity());
  std::copy_n(from.states.begin(), n, to.states.begin());
  std::copy_n(from.inputs.begin(), n, to.inputs.begin());
  std::copy_n(from.distance.begin(), n, to.distance.begin());
  std::copy_n(from.path_s.begin(), n, to.path_s.begin());
  to.count = n;
  to.dt = from.dt;
}

template <class Model, int MaxObstacles>
class Lookahead {
 public:
  using State = typename Model::State;
  using Filter = SafetyFilter<Model, MaxObstacles>;
  using Request = LookaheadRequest<Model, MaxObstacles>;
  using Handoff = DetourHandoff<Model>;

  /// `filter_config`: the acting filter's, for the level-set check (detour.level_sets).
  Lookahead(const Model& model, const Reference<Model>& reference, const SafetyFilterConfig& filter_config,
            double cruise_speed, const DetourSettings& settings)
      : planner_(model, reference, clearance_points(filter_config, model, cruise_speed), settings, MaxObstacles),
        checker_(model, filter_config),
        current_(planner_.detour().capacity()),
        handoffs_(Handoff(planner_.detour().capacity())) {}
  Lookahead(const Lookahead&) = delete;
  Lookahead& operator=(const Lookahead&) = delete;

  bool enabled() const { return planner_.enabled(); }
  /// The samples a detour holds at most.
  int capacity() const { return current_.capacity(); }
  const DetourSettings& settings() const { return planner_.settings(); }

  // ---- the step's side ----
  LatestSlot<Request>& requests() { return requests_; }
  LatestSlot<LookaheadFindings>& findings() { return findings_; }
  LatestSlot<Handoff>& handoffs() { return handoffs_; }

  // ---- the look-ahead's side (one thread at a time) ----
  /// Answers the latest request not yet answered. Returns the samples it examined (0: none new).
  /// Bounded work (the planner's lookahead and candidates_per_step), no allocation, never throws.
  long run() {
    if (!requests_.take()) return 0;
    const Request& r = requests_.taken();
    const long before = planner_.lookahead_samples();
    answer(r);
    LookaheadFindings& f = findings_.writing();
    f.answered = r.seq;
    f.epoch = epoch_;
    f.path_obstructed = path_obstructed_;
    f.no_detour = no_detour_;
    f.drive = drive_;
    f.samples = planner_.lookahead_samples() - before;
    findings_.publish();
    return f.samples;
  }

 private:
  void answer(const Request& r) {
    if (r.epoch != epoch_) {  // the step forgot: so does the search
      epoch_ = r.epoch;
      searching_ = false;
      next_check_t_ = last_check_t_ = -INFINITY;
      path_obstructed_ = no_detour_ = false;
      drive_ = 0;
    }
    if (drive_ != 0 && r.adopted == drive_ && !r.on_detour) {  // the step has driven it back to the path
      drive_ = 0;
      path_obstructed_ = no_detour_ = false;
    }
    const ObstacleView obstacles{r.obstacles.data(), r.num_obstacles};
    const bool driving = drive_ != 0;  // adopted, or handed over and not yet adopted
    const double period = planner_.settings().check_period;
    if (!searching_ &&
        (r.t >= next_check_t_ - 1e-9 || (r.blocked && !driving && r.t >= last_check_t_ + 0.5 * period))) {
      last_check_t_ = r.t;
      next_check_t_ = r.t + period;
      // The detour being driven, re-checked against the obstacles as they are now: something moved
      // into it, look again from here.
      if (driving && r.adopted == drive_ && !planner_.still_clear(current_, r.detour_cell, r.detour_elapsed, obstacles))
        drive_ = 0;
      if (drive_ == 0) {
        const DetourOutcome o = planner_.check(r.x, r.u_last, r.place, obstacles);
        path_obstructed_ = o != DetourOutcome::kClear;
        no_detour_ = false;
        searching_ = o == DetourOutcome::kSearching;
      }
    }
    if (!searching_) return;
    // A candidate must keep every state inside every level set of the filter's barriers (with
    // detour.level_sets; a filter of its own, so that checking does not disturb the one that acts).
    const auto inside = [this](const State& xs, ObstacleView moved) {
      checker_.evaluate(xs, moved, check_result_);
      return check_result_.in_level_sets && !check_result_.inside_safety_distance;
    };
    const DetourOutcome o =
        planner_.try_candidates(r.x, r.u_last, r.place, obstacles, inside, planner_.settings().candidates_per_step);
    if (o != DetourOutcome::kSearching) searching_ = false;
    no_detour_ = o == DetourOutcome::kNoDetour;
    if (o == DetourOutcome::kDetour) {
      std::swap(current_, planner_.detour());
      drive_ = ++generation_;
      Handoff& h = handoffs_.writing();
      h.generation = drive_;
      h.offset = planner_.chosen_offset();
      h.start_t = r.t;
      copy_samples(current_, h.samples);
      handoffs_.publish();
    }
  }

  DetourPlanner<Model> planner_;
  Filter checker_;
  typename Filter::Result check_result_{};
  RolloutSamples<Model> current_;  // the detour handed over last (re-checked while driven)
  LatestSlot<Request> requests_;
  LatestSlot<LookaheadFindings> findings_;
  LatestSlot<Handoff> handoffs_;
  std::uint32_t epoch_ = 0;
  std::uint32_t generation_ = 0;
  std::uint32_t drive_ = 0;
  bool searching_ = false;
  bool path_obstructed_ = false, no_detour_ = false;
  double next_check_t_ = -INFINITY, last_check_t_ = -INFINITY;
};

}  // namespace mcbf
