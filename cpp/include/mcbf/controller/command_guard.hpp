#pragma once
// The vehicle's side of a command: what a drive-by-wire interface applies between the commands it
// receives, so that a controller that stops answering leaves the vehicle braking along the stop its
// filter verified, not driving on at the last input.
//
// Each command says until when its input may be applied and which stop follows it (Command::stop:
// the backup manoeuvre of the plan the filter verified, backup.md). The guard applies the input until
// then. When no newer command has come by that time, it brakes by that manoeuvre from the vehicle's
// own state, the input recomputed every period from the moment the command lapsed: the law the check
// integrated (backup_input), on the grid it integrated it on. It goes on braking (at rest: holding)
// until a newer command comes. A command older than the one held is ignored.
//
// Time is the vehicle's clock in whole microseconds, as LCM's utime carries it. No allocation, no
// exception: the embedder calls input() at its actuation rate.

#include <cmath>
#include <cstdint>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/controller/command.hpp"

namespace mcbf {

/// One command as the vehicle receives it.
template <class Model>
struct GuardedCommand {
  typename Model::Input u = Model::Input::Zero();         ///< the input to apply (physical)
  int64_t valid_until = 0;                                ///< apply u before this utime [µs]
  BackupManoeuvre stop = BackupManoeuvre::kHoldSteering;  ///< then brake by this manoeuvre
  double period = 0.2;                                    ///< the stop's input is recomputed every period [s]
};

template <class Model>
class CommandGuard {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;

  /// `speed_error`: the declared bound on the speed estimate's error, as the controller's filter has it
  /// (the MSTTR's stop then brakes by its low-gain law, fail_safe.hpp).
  explicit CommandGuard(const Model& model, double speed_error = 0.0) : model_(model), speed_error_(speed_error) {}

  /// A command received. Returns false (and keeps the one held) when it lapses before the one held
  /// does: a command overtaken on the way. A newer command ends a stop in progress.
  bool receive(const GuardedCommand<Model>& c) {
    if (has_command_ && c.valid_until < command_.valid_until) return false;
    command_ = c;
    has_command_ = true;
    stopping_ = false;
    return true;
  }

  /// The input to apply from `utime` on, from the vehicle's state x: zero before any command, the
  /// command's before it lapses (utime < valid_until), then its stop. x is read only when the stop's input is
  /// (re)computed.
  const Input& input(int64_t utime, const State& x) {
    if (!has_command_) return zero_;
    if (utime < command_.valid_until) return command_.u;
    const int64_t period_us = period_us_of(command_.period);
    if (!stopping_) {
      stopping_ = true;
      last_ = command_.u;
      next_update_ = command_.valid_until;
    }
    if (utime >= next_update_) {
      last_ = backup_input(model_, x, last_, command_.stop, command_.period, speed_error_);
      // The grid of the check: the lapse, then one period after another (skipping any missed).
      const int64_t behind = (utime - next_update_) / period_us;
      next_update_ += (behind + 1) * period_us;
    }
    return last_;
  }

  bool has_command() const { return has_command_; }
  /// The last command lapsed and the vehicle brakes by its stop.
  bool stopping() const { return stopping_; }
  const GuardedCommand<Model>& command() const { return command_; }

 private:
  static int64_t period_us_of(double period) {
    const double us = period * 1e6;
    return us >= 1.0 && us < 1e12 ? static_cast<int64_t>(std::llround(us)) : 200000;  // a bad period: 0.2 s
  }

  Model model_;
  double speed_error_;
  GuardedCommand<Model> command_{};
  bool has_command_ = false;
  bool stopping_ = false;
  int64_t next_update_ = 0;
  Input last_ = Input::Zero();
  Input zero_ = Input::Zero();
};

}  // namespace mcbf
