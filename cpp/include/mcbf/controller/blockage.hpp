#pragma once
// Blockage: the vehicle makes no progress along its path while the safety filter holds it back.
// A safety layer must say so rather than stand still with status ok: the controller reports
// `blocked`, with the barriers that hold the vehicle (the active rows of the safety QP).
//
// Progress is the arc length of the vehicle's place on the path (tracking/progress.hpp), counted in
// steps of at least min_progress. The vehicle is stalled since the end of the last step completed
// at a rate of at least min_progress per `blocked_after` (a slower one is a creep, not progress); it
// is blocked when stalled for
// `blocked_after` seconds, the filter has changed the nominal input within the last
// kInterventionMemory seconds (a vehicle standing still at the end of its path, or waiting for a
// reference that has not started, is not held by anything), and the path's end is not reached.
// A vehicle whose progress has reached the path's end but that stands off it, farther than
// finish_distance from the end, is blocked too, filter or not: nothing will bring it there (the
// reference has stopped), and it must not stand there saying ok.

#include <algorithm>
#include <cmath>

#include "mcbf/cbf/result.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace mcbf {

/// Barriers named as holding a blocked vehicle, at most this many.
constexpr int kMaxBlockingBarriers = 4;

struct BlockageState {
  bool blocked = false;
  double stalled_for = 0.0;  ///< time since the furthest progress was last improved [s]
  int num_blocking = 0;
  BarrierId blocking[kMaxBlockingBarriers] = {};
};

class BlockageMonitor {
 public:
  /// How long after the filter last changed the input it still counts as holding the vehicle [s].
  static constexpr double kInterventionMemory = 1.0;

  explicit BlockageMonitor(const ProgressSpec& spec)
      : spec_(spec), min_progress_(spec.min_progress), blocked_after_(spec.blocked_after) {}

  /// The declared bound on the estimate's position error [m]. The progress is measured from the
  /// estimate, so two readings of a vehicle at rest may differ by twice it: only a step of
  /// min_progress + 2 e is certain to be progress, and the rate asked of a vehicle stays the same
  /// (min_progress per blocked_after), so the window grows in proportion. Noise then neither fakes
  /// progress (a vehicle rocking at rest reads as steps of a metre) nor hides it. 0: the exact rule.
  void set_position_error(double e) {
    error_ = std::isfinite(e) ? std::max(0.0, e) : 0.0;
    min_progress_ = spec_.min_progress + 2.0 * error_;
    blocked_after_ =
        spec_.min_progress > 0.0 ? spec_.blocked_after * min_progress_ / spec_.min_progress : spec_.blocked_after;
  }

  void reset() {
    has_mark_ = false;
    last_intervention_t_ = -INFINITY;
    state_ = BlockageState{};
  }

  /// One step at time t: the progress [m], whether the path's end is reached (finished: the vehicle
  /// is there; at_end: its progress is, wherever the vehicle stands), whether the filter changed the
  /// nominal input at this step, and the filter's result (for the barriers that hold).
  template <class FilterResult>
  const BlockageState& update(double t, double progress, bool finished, bool at_end, bool intervened,
                              const FilterResult* filter) {
    if (has_mark_ && t < mark_t_) has_mark_ = false;  // a clock that went back: start over
    if (!has_mark_ || progress > mark_s_ + min_progress_) {
      // A step completed while moving slower than min_progress per blocked_after (since the last
      // update) is a creep (a vehicle held by the filter edging forward a few millimetres a step), not
      // progress: it stays stalled since before. The rate is the latest one, not the step's mean: a
      // vehicle that stood and now drives, or whose state jumped far along the path, is progressing.
      // Under a declared position error one update's step is mostly noise: the rate is the least the
      // progress since the last mark can be (the readings' 2e taken off), over the time since it.
      const double step = error_ > 0.0 ? progress - mark_s_ - 2.0 * error_ : progress - last_s_;
      const double over = error_ > 0.0 ? t - mark_t_ : t - last_t_;
      const bool crept = has_mark_ && step * blocked_after_ < min_progress_ * over;
      if (!crept) stalled_since_ = t;
      mark_s_ = progress;
      mark_t_ = t;
      has_mark_ = true;
    }
    last_s_ = progress;
    last_t_ = t;
    if (intervened) last_intervention_t_ = t;
    state_.stalled_for = t - stalled_since_;
    state_.blocked = !finished && state_.stalled_for >= blocked_after_ &&
                     (at_end || t - last_intervention_t_ <= kInterventionMemory);
    state_.num_blocking = 0;
    if (state_.blocked && filter != nullptr) name_blocking(*filter);
    return state_;
  }

  const BlockageState& state() const { return state_; }

 private:
  /// The active rows of the safety QP, largest multiplier first; without any (a relaxed QP, a
  /// nominal input the filter only clipped), the barrier with the smallest value.
  template <class FilterResult>
  void name_blocking(const FilterResult& r) {
    int order[kMaxBlockingBarriers];
    int n = 0;
    for (int i = 0; i < r.num_barriers; ++i) {
      if (!r.barriers[i].active) continue;
      int k = std::min(n, kMaxBlockingBarriers - 1);
      if (n == kMaxBlockingBarriers && r.barriers[i].multiplier <= r.barriers[order[k]].multiplier) continue;
      while (k > 0 && r.barriers[order[k - 1]].multiplier < r.barriers[i].multiplier) {
        order[k] = order[k - 1];
        --k;
      }
      order[k] = i;
      n = std::min(n + 1, kMaxBlockingBarriers);
    }
    if (n == 0 && r.num_barriers > 0) {
      int lowest = 0;
      for (int i = 1; i < r.num_barriers; ++i)
        if (r.barriers[i].h < r.barriers[lowest].h) lowest = i;
      order[n++] = lowest;
    }
    // The backup check holding the vehicle back for an obstacle names it first: it is the reason the
    // answer of the QP (whose rows may all be inactive) was not applied.
    int m = 0;
    if (r.backup_rejected.violation == BackupViolation::kObstacle && r.backup_blend < 1.0)
      state_.blocking[m++] =
          BarrierId{BarrierKind::kObstacle, r.backup_rejected.point, r.backup_rejected.obstacle, true};
    for (int k = 0; k < n && m < kMaxBlockingBarriers; ++k)
      if (!(m > 0 && r.barriers[order[k]].id == state_.blocking[0])) state_.blocking[m++] = r.barriers[order[k]].id;
    state_.num_blocking = m;
  }

  ProgressSpec spec_;
  double min_progress_, blocked_after_;  ///< the spec's, grown by the declared position error
  double error_ = 0.0;                   ///< the declared position error [m]
  bool has_mark_ = false;
  double mark_s_ = 0.0, mark_t_ = 0.0;  ///< the last step of min_progress: where and when
  double stalled_since_ = 0.0;          ///< the end of the last step that was progress, not a creep
  double last_s_ = 0.0, last_t_ = 0.0;  ///< the previous update's progress and time
  double last_intervention_t_ = -INFINITY;
  BlockageState state_{};
};

}  // namespace mcbf
