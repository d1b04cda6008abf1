// A safety filter configured in code is the one a scenario file configures: the backup check is on and
// its settings are the same, so that an embedded controller is the tested one.
#include <gtest/gtest.h>

#include "mcbf/cbf/config.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/scenario/config.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace mcbf {
namespace {

TEST(BackupDefaults, CodeAndFileConfigureTheSameCheck) {
  const BackupSettings code = SafetyFilterConfig{}.backup;
  EXPECT_TRUE(code.enabled);
  EXPECT_TRUE(default_config(Msttr{}).backup.enabled);
  EXPECT_TRUE(default_config(Ssttr{}).backup.enabled);
  EXPECT_TRUE(paper_config(Msttr{}).backup.enabled);

  // A scenario with nothing said: the filter's period is the MPC's ts and the check's step the plant's.
  const Scenario s = parse_scenario("name = \"case\"\n[reference]\nsegments = [{ line = 30.0 }]\n", "case.toml");
  const BackupSettings file = filter_config(s, Msttr{}, SafetyScheme::kMultiCbf).backup;
  EXPECT_EQ(file.enabled, code.enabled);
  EXPECT_EQ(file.horizon, code.horizon);
  EXPECT_EQ(file.stop_speed, code.stop_speed);
  EXPECT_EQ(file.period, code.period);
  EXPECT_EQ(s.mpc.ts, code.period);
  EXPECT_EQ(file.substep, code.substep);
  EXPECT_EQ(s.simulation.substep, code.substep);
}

TEST(BackupDefaults, AFilterBuiltInCodeChecksItsAnswers) {
  // A filter of default_config runs the check: its answer carries the check's outcome.
  const Msttr model;
  SafetyFilter<Msttr, 8> filter(model, default_config(model));
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 4.0;
  const Obstacle ahead{14.0, 0.0, 1.0};
  SafetyFilter<Msttr, 8>::Result r;
  filter.filter(x, ObstacleView{&ahead, 1}, Msttr::Input::Zero(), r);
  EXPECT_NE(r.backup, BackupOutcome::kOff);
}

}  // namespace
}  // namespace mcbf
