#include "mcbf/scenario/search.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "did_you_mean.hpp"
#include "mcbf/scenario/scenario.hpp"

namespace fs = std::filesystem;

namespace mcbf {
namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

// Only detail:: functions here: the inline ones of search.hpp belong to the caller's translation
// unit (they read its MCBF_INSTALLED_SCENARIO_DIR), and must not be compiled into the library.
namespace detail {

std::vector<std::string> scenario_dirs(const std::vector<std::string>& extra, const std::string& installed) {
  std::vector<fs::path> candidates(extra.begin(), extra.end());
  if (const char* env = std::getenv("MCBF_SCENARIO_PATH")) {
    std::string list = env;
    for (size_t start = 0; start <= list.size();) {
      const size_t end = std::min(list.find(':', start), list.size());
      if (end > start) candidates.emplace_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "mcbf" / "scenarios");
  if (!installed.empty()) candidates.emplace_back(installed);
#ifdef MCBF_INSTALL_SCENARIO_DIR
  candidates.emplace_back(MCBF_INSTALL_SCENARIO_DIR);
#endif
#ifdef MCBF_SOURCE_SCENARIO_DIR
  candidates.emplace_back(MCBF_SOURCE_SCENARIO_DIR);
#endif
  std::vector<std::string> out;
  for (const auto& c : candidates) {
    if (!is_dir(c)) continue;
    const std::string dir = fs::weakly_canonical(c, ec).string();
    if (std::find(out.begin(), out.end(), dir) == out.end()) out.push_back(dir);
  }
  return out;
}

std::vector<std::string> shipped_scenarios(const std::vector<std::string>& extra, const std::string& installed) {
  std::vector<std::string> names;
  for (const auto& dir : scenario_dirs(extra, installed)) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".toml" && is_file(entry.path())) names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string find_scenario(const std::string& name_or_path, const std::vector<std::string>& extra,
                          const std::string& installed) {
  const fs::path given(name_or_path);
  if (is_file(given)) return name_or_path;
  const bool looks_like_path = given.extension() == ".toml" || name_or_path.find('/') != std::string::npos;
  if (!looks_like_path && !name_or_path.empty()) {
    for (const auto& dir : scenario_dirs(extra, installed)) {
      const fs::path file = fs::path(dir) / (name_or_path + ".toml");
      if (is_file(file)) return file.string();
    }
  }
  if (looks_like_path) return name_or_path;
  const auto names = shipped_scenarios(extra, installed);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  const std::string guess = detail::closest(name_or_path, names);
  throw ScenarioError(name_or_path + ": no such scenario" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                      ": not a file, and not a shipped scenario (shipped: " + (list.empty() ? "none" : list) + ")");
}

}  // namespace detail
}  // namespace mcbf
