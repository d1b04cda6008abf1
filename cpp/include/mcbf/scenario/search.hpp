#pragma once
// Where the shipped scenarios are, so that a name ("turn90") means the same file from C++ as from
// Python: `mcbf-controller --scenario turn90`, `mcbf::load_scenario("turn90")` and `mcbf run turn90`.

#include <string>
#include <vector>

namespace mcbf {

/// The folders searched for shipped scenarios, in order, those that exist:
///   the `extra` folders (Python passes its package's scenarios/ first);
///   each folder of $MCBF_SCENARIO_PATH (':'-separated);
///   <folder of the running executable>/../share/mcbf/scenarios (the installed apps, a venv's bin);
///   the install prefix's share/mcbf/scenarios (`cmake --install`), as configured;
///   the source tree's scenarios/ this library was built from (binaries of a build tree).
std::vector<std::string> scenario_dirs(const std::vector<std::string>& extra = {});

/// The names of the shipped scenarios (the *.toml files of scenario_dirs()), sorted, each once.
std::vector<std::string> shipped_scenarios(const std::vector<std::string>& extra = {});

/// The file a scenario argument means: an existing file as it is; else a shipped name (no '/', no
/// ".toml") in the first folder that has it; else, if it looks like a path, the path as it is (reading
/// it then reports the problem). Otherwise throws ScenarioError:
///   "turn91: no such scenario (did you mean 'turn90'?): not a file, and not a shipped scenario
///    (shipped: cluttered, turn90)".
std::string find_scenario(const std::string& name_or_path, const std::vector<std::string>& extra = {});

}  // namespace mcbf
