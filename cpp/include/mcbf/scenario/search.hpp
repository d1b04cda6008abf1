#pragma once
// Where the shipped scenarios are, so that a name ("turn90") means the same file from C++ as from
// Python: `mcbf-controller --scenario turn90`, `mcbf::load_scenario("turn90")` and `mcbf run turn90`.
//
// An installed package is found by its users, not by itself: libmcbf.a cannot know which prefix its
// files were copied to (`cmake --install --prefix` anywhere, a moved folder). find_package(mcbf)
// therefore gives every translation unit that links mcbf::mcbf the definition
// MCBF_INSTALLED_SCENARIO_DIR, that prefix's share/mcbf/scenarios, and the inline functions below
// pass it to the library from the user's own code. The library's compiled sources never call these
// inline functions (they call the detail:: ones), so each program has one definition of them.

#include <string>
#include <vector>

namespace mcbf {

/// The share/mcbf/scenarios of the installed package this translation unit was compiled against
/// (find_package(mcbf)); "" in the library's own build tree.
inline const char* installed_scenario_dir() {
#ifdef MCBF_INSTALLED_SCENARIO_DIR
  return MCBF_INSTALLED_SCENARIO_DIR;
#else
  return "";
#endif
}

namespace detail {
// The library's side of the functions below; `installed` is installed_scenario_dir() of the caller.
std::vector<std::string> scenario_dirs(const std::vector<std::string>& extra, const std::string& installed);
std::vector<std::string> shipped_scenarios(const std::vector<std::string>& extra, const std::string& installed);
std::string find_scenario(const std::string& name_or_path, const std::vector<std::string>& extra,
                          const std::string& installed);
}  // namespace detail

/// The folders searched for shipped scenarios, in order, those that exist:
///   the `extra` folders (Python passes its package's scenarios/ first);
///   each folder of $MCBF_SCENARIO_PATH (':'-separated);
///   <folder of the running executable>/../share/mcbf/scenarios (the installed apps, a venv's bin);
///   installed_scenario_dir(): the package found by find_package(mcbf), wherever it was installed;
///   the install prefix's share/mcbf/scenarios (`cmake --install`), as configured;
///   the source tree's scenarios/ this library was built from (binaries of a build tree).
inline std::vector<std::string> scenario_dirs(const std::vector<std::string>& extra = {}) {
  return detail::scenario_dirs(extra, installed_scenario_dir());
}

/// The names of the shipped scenarios (the *.toml files of scenario_dirs()), sorted, each once.
inline std::vector<std::string> shipped_scenarios(const std::vector<std::string>& extra = {}) {
  return detail::shipped_scenarios(extra, installed_scenario_dir());
}

/// The file a scenario argument means: an existing file as it is; else a shipped name (no '/', no
/// ".toml") in the first folder that has it; else, if it looks like a path, the path as it is (reading
/// it then reports the problem). Otherwise throws ScenarioError:
///   "turn91: no such scenario (did you mean 'turn90'?): not a file, and not a shipped scenario
///    (shipped: cluttered, turn90)".
inline std::string find_scenario(const std::string& name_or_path, const std::vector<std::string>& extra = {}) {
  return detail::find_scenario(name_or_path, extra, installed_scenario_dir());
}

}  // namespace mcbf
