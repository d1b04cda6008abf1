#pragma once
// The backup check's settings (backup.hpp), apart from the check so that a scenario can hold them
// without the check's machinery.

namespace mcbf {

/// How the backup check runs (SafetyFilterConfig::backup, scenario [safety.backup]). These defaults are
/// the scenario file's too (BackupSpec takes them from here): a filter built in code is the tested one.
struct BackupSettings {
  bool enabled = true;       ///< off: the paper's filter (the HOCBF QP, its slack when infeasible)
  double period = 0.2;       ///< [s] how long the filter's input is held: the filter's period
  double substep = 0.01;     ///< [s] RK4 step of the check: the plant's sub-step makes it exact
  double horizon = 20.0;     ///< [s] the longest manoeuvre checked; one not stopped by then is not verified
  double stop_speed = 0.05;  ///< [m/s] the manoeuvre counts as stopped below this speed
};

}  // namespace mcbf
