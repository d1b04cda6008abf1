// The scenario parser from C++: a good file, each class of error (file, key and problem named), and an
// exact round trip through to_toml. The exhaustive list of errors is in tests/python/unit/test_scenario.py.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/scenario/search.hpp"
#include "toml_text.hpp"

namespace mcbf {
namespace {

const std::string kRoot = std::string(__FILE__).substr(0, std::string(__FILE__).rfind("/tests/cpp/"));
const std::string kBase = "name = \"case\"\n";
const std::string kRef = "[reference]\nsegments = [{ line = 30.0 }]\n";

/// The message of the ScenarioError that parsing `text` throws ("" when it does not throw).
std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "case.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, ShippedTurn90Loads) {
  const Scenario s = load_scenario(kRoot + "/scenarios/turn90.toml");
  EXPECT_EQ(s.name, "turn90");
  EXPECT_EQ(s.model, ModelKind::kMsttr);
  ASSERT_EQ(s.reference.segments.size(), 3u);
  EXPECT_EQ(s.reference.segments[0].line, 30.0);
  EXPECT_TRUE(s.reference.segments[1].is_arc());
  EXPECT_EQ(s.reference.segments[1].arc_radius, 8.0);
  EXPECT_EQ(s.reference.segments[1].turn_deg, 90.0);
  EXPECT_EQ(s.reference.segments[2].line, 40.0);
  EXPECT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.initial.lateral_offset, 1.0);
  EXPECT_EQ(s.initial.heading_offset, 0.2);
}

TEST(Scenario, DefaultsAreThePapers) {
  const Scenario s = parse_scenario(kBase + kRef);
  EXPECT_EQ(s.vehicle.l1, 2.5);
  EXPECT_EQ(s.vehicle.l2, 5.5);
  EXPECT_EQ(s.vehicle.limits.jerk_max, 2.5);
  EXPECT_EQ(s.vehicle.limits.omega2_max, 0.5);
  EXPECT_EQ(s.mpc.horizon, 5);
  EXPECT_EQ(s.mpc.ts, 0.2);
  ASSERT_TRUE(s.safety.msttr_gains.tractor.of(3));
  EXPECT_EQ(*s.safety.msttr_gains.tractor.of(3), (std::vector<double>{1, 2, 2}));  // K1 at the rear axle
  EXPECT_EQ(*s.safety.msttr_gains.trailer.of(2), (std::vector<double>{4, 4}));     // K2
  // The vehicle's own boxes covered unless points are given: 4 + 5 discs for the default boxes (the
  // paper's discs would leave the tractor's front corners and most of the trailer out).
  EXPECT_EQ(s.safety.covering.kind, CoveringKind::kFootprint);
  EXPECT_TRUE(s.safety.points.empty());
  EXPECT_EQ(resolve_covering(s).size(), 9u);
  EXPECT_EQ(ssttr_params(s.vehicle).limits.delta1_max, 0.784);
}

TEST(Scenario, IntegerAcceptedWhereAFloatIsExpected) {
  const Scenario s = parse_scenario(kBase + "[limits]\nv_max = 15\n" + kRef);
  EXPECT_EQ(s.vehicle.limits.v_max, 15.0);
}

struct ErrorCase {
  const char* what;
  std::string text;
  std::string expected;  // a part of the message naming the key and the problem
};

TEST(Scenario, EachErrorClassNamesFileKeyAndProblem) {
  const std::string obstacle = "[[obstacles]]\nx = 1.0\ny = 2.0\nradius = 1.0\n";
  const ErrorCase cases[] = {
      {"syntax", kBase + "[reference\n", "case.toml:2:"},
      {"unknown key", kBase + kRef + "[safety]\nschem = \"ecbf\"\n",
       "safety.schem: unknown key (did you mean \"scheme\"?)"},
      {"missing", kBase + "[reference]\nspeed = 4.0\n", "reference.segments: missing"},
      {"wrong type", kBase + kRef + "[limits]\nv_max = \"fast\"\n",
       "limits.v_max = \"fast\": expected a finite number > 0"},
      {"nan", kBase + kRef + obstacle + obstacle + "[[obstacles]]\nx = nan\ny = 0.0\nradius = 1.0\n",
       "obstacles[2].x = nan: expected a finite number"},
      {"non-positive", kBase + kRef + obstacle + obstacle + "[[obstacles]]\nx = 0.0\ny = 0.0\nradius = -1.0\n",
       "obstacles[2].radius = -1.0: expected a finite number > 0"},
      {"length", kBase + kRef + "[safety.gains.msttr]\ntractor = { 3 = [1.0, 2.0] }\n",
       "safety.gains.msttr.tractor.3 = [1.0, 2.0]: expected a list of 3 numbers, got 2"},
      {"uncovered", kBase + kRef + "[[safety.points]]\nbody = \"tractor\"\n[[safety.points]]\nbody = \"trailer\"\n",
       "safety.points: the tractor's box (3.5 m ahead, 1 m behind, 2 m wide) is not covered: the front-left corner "
       "(3.500, 1.000) lies outside every tractor point's disc"},
      {"enum", kBase + kRef + "[safety]\nscheme = \"cbf\"\n", "expected one of \"multi-cbf\", \"ecbf\", \"none\""},
      {"negative speed", kBase + kRef + "[initial]\nspeed = -1.0\n",
       "initial.speed = -1.0: expected a finite number >= 0"},
      {"segment", kBase + "[reference]\nsegments = [{ line = 1.0 }, { arc_radius = 15.0, turn_deg = 0.0 }]\n",
       "reference.segments[1].turn_deg = 0.0"},
      {"horizon", kBase + kRef + "[mpc]\nhorizon = 10\n", "only a horizon of 5 steps is compiled in"},
  };
  for (const ErrorCase& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_EQ(message.rfind("case.toml", 0), 0u) << c.what << ": " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.what << ": " << message;
  }
}

TEST(Scenario, FileNotFoundNamesTheFile) {
  try {
    load_scenario("/nonexistent/dir/x.toml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.toml: cannot read the scenario file"), std::string::npos)
        << e.what();
  }
}

TEST(Scenario, ShippedNamesAreFoundLikeFiles) {
  // The source tree's scenarios/ is searched by a build tree's binaries: the name loads the file.
  EXPECT_EQ(load_scenario("turn90").name, "turn90");
  const auto names = shipped_scenarios();
  EXPECT_NE(std::find(names.begin(), names.end(), "cluttered"), names.end());
  // $MCBF_SCENARIO_PATH comes before the shipped folders; an unknown name lists what there is.
  const std::string dir = testing::TempDir() + "mcbf_scenario_path";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/mine.toml") << "name = \"mine\"\n" << kRef;
  setenv("MCBF_SCENARIO_PATH", ("/nonexistent:" + dir).c_str(), 1);
  EXPECT_EQ(find_scenario("mine"), std::filesystem::canonical(dir).string() + "/mine.toml");
  EXPECT_EQ(load_scenario("mine").name, "mine");
  try {
    find_scenario("turn91");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "turn91: no such scenario (did you mean 'turn90'?): not a file, and not a "
                  "shipped scenario (shipped: cluttered, crossing, mine, semi, semi_gate, turn90, yard)"),
              std::string::npos)
        << e.what();
  }
  unsetenv("MCBF_SCENARIO_PATH");
  // Something that looks like a path is a path: reading it reports the problem.
  EXPECT_EQ(find_scenario("nowhere/turn90"), "nowhere/turn90");
  EXPECT_EQ(find_scenario("turn90x.toml"), "turn90x.toml");
}

TEST(Scenario, InstalledPackageIsSearchedAfterTheUsersFoldersAndBeforeTheSourceTree) {
  // The users of an installed package hand the library its share/mcbf/scenarios (their
  // installed_scenario_dir(), from find_package(mcbf)); a build tree's binaries have none.
  EXPECT_STREQ(installed_scenario_dir(), "");
  const std::string installed = testing::TempDir() + "mcbf_installed_prefix/share/mcbf/scenarios";
  std::filesystem::create_directories(installed);
  std::ofstream(installed + "/turn90.toml") << "name = \"installed_turn90\"\n" << kRef;
  std::ofstream(installed + "/only_installed.toml") << "name = \"only_installed\"\n" << kRef;
  const std::string installed_dir = std::filesystem::canonical(installed).string();

  EXPECT_EQ(detail::find_scenario("turn90", {}, installed), installed_dir + "/turn90.toml");
  EXPECT_EQ(detail::load_scenario("only_installed", installed).name, "only_installed");
  const auto names = detail::shipped_scenarios({}, installed);
  EXPECT_NE(std::find(names.begin(), names.end(), "only_installed"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "cluttered"), names.end());  // still the source tree's too
  const auto dirs = detail::scenario_dirs({}, installed);
  const auto at = [&](const std::string& dir) { return std::find(dirs.begin(), dirs.end(), dir) - dirs.begin(); };
  EXPECT_LT(at(installed_dir), at(std::filesystem::canonical(kRoot + "/scenarios").string()));

  // $MCBF_SCENARIO_PATH still comes first: a user's folder overrides the installed files.
  const std::string mine = testing::TempDir() + "mcbf_users_scenarios";
  std::filesystem::create_directories(mine);
  std::ofstream(mine + "/turn90.toml") << "name = \"users_turn90\"\n" << kRef;
  setenv("MCBF_SCENARIO_PATH", mine.c_str(), 1);
  EXPECT_EQ(detail::load_scenario("turn90", installed).name, "users_turn90");
  unsetenv("MCBF_SCENARIO_PATH");
  EXPECT_EQ(detail::load_scenario("turn90", installed).name, "installed_turn90");
}

TEST(Scenario, ErrorIsAnInvalidArgument) { EXPECT_THROW(parse_scenario("name = 1\n" + kRef), std::invalid_argument); }

TEST(Scenario, RoundTripIsExact) {
  const std::string text = kBase + "model = \"ssttr\"\n" + kRef +
                           "[initial]\nspeed = 0.1\npsi = -0.3\n"
                           "[safety]\nscheme = \"ecbf\"\nperiod = 0.05\nslack_weight = 1e-7\n"
                           "[[obstacles]]\nx = 0.30000000000000004\ny = 1e300\nradius = 5e-324\nvx = -0.1\n"
                           "[campaign]\n\"obstacles[0].x\" = [-1, 1]\n";
  const Scenario a = parse_scenario(text, "a");
  const Scenario b = parse_scenario(to_toml(a), "b");
  EXPECT_EQ(to_toml(a), to_toml(b));
  // Field by field, independently of the writer's text.
  EXPECT_EQ(b.model, ModelKind::kSsttr);
  EXPECT_EQ(b.safety.scheme, SafetyScheme::kEcbf);
  EXPECT_EQ(b.safety.period, 0.05);
  EXPECT_EQ(b.safety.slack_weight, 1e-7);
  ASSERT_TRUE(b.initial.speed && b.initial.psi);
  EXPECT_EQ(*b.initial.speed, 0.1);
  EXPECT_EQ(*b.initial.psi, -0.3);
  ASSERT_EQ(b.obstacles.size(), 1u);
  EXPECT_EQ(b.obstacles[0].x, 0.1 + 0.2);
  EXPECT_EQ(b.obstacles[0].y, 1e300);
  EXPECT_EQ(b.obstacles[0].radius, 5e-324);
  EXPECT_EQ(b.obstacles[0].vx, -0.1);
  ASSERT_EQ(b.campaign.size(), 1u);
  EXPECT_EQ(b.campaign[0].key, "obstacles[0].x");
  EXPECT_EQ(b.campaign[0].low, -1.0);
  EXPECT_EQ(b.reference.segments.size(), a.reference.segments.size());
  EXPECT_EQ(b.safety.points.size(), a.safety.points.size());
}

TEST(Scenario, EnumNames) {
  for (ModelKind m : {ModelKind::kMsttr, ModelKind::kSsttr}) {
    ModelKind back{};
    ASSERT_TRUE(from_string(to_string(m), back));
    EXPECT_EQ(back, m);
  }
  SafetyScheme s = SafetyScheme::kNone;
  EXPECT_FALSE(from_string("cbf", s));
  EXPECT_EQ(s, SafetyScheme::kNone);
  EXPECT_TRUE(from_string("multi-cbf", s));
  EXPECT_EQ(s, SafetyScheme::kMultiCbf);
}

TEST(TomlText, ShortestExactNumbers) {
  EXPECT_EQ(toml_text::format_double(0.2), "0.2");
  EXPECT_EQ(toml_text::format_double(3.0), "3.0");
  EXPECT_EQ(toml_text::format_double(1e6), "1000000.0");
  EXPECT_EQ(toml_text::format_double(-0.05), "-0.05");
  for (double v : {0.1 + 0.2, 1.0 / 3.0, 1e-12, 6.02e23, -2.5e-300}) {
    const std::string text = toml_text::format_double(v);
    EXPECT_EQ(std::stod(text), v) << text;
  }
}

}  // namespace
}  // namespace mcbf
