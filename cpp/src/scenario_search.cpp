#include "mcbf/scenario_search.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "mcbf/scenario.hpp"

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

// Levenshtein distance, for "did you mean": names are a few characters long.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string closest(const std::string& name, const std::vector<std::string>& names) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, name.size() / 3) + 1;  // at most a third of it wrong
  for (const auto& n : names) {
    const size_t d = edit_distance(name, n);
    if (d < best_distance) best = n, best_distance = d;
  }
  return best;
}

}  // namespace

std::vector<std::string> scenario_dirs(const std::vector<std::string>& extra) {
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

std::vector<std::string> shipped_scenarios(const std::vector<std::string>& extra) {
  std::vector<std::string> names;
  for (const auto& dir : scenario_dirs(extra)) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".toml" && is_file(entry.path())) names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string find_scenario(const std::string& name_or_path, const std::vector<std::string>& extra) {
  const fs::path given(name_or_path);
  if (is_file(given)) return name_or_path;
  const bool looks_like_path = given.extension() == ".toml" || name_or_path.find('/') != std::string::npos;
  if (!looks_like_path && !name_or_path.empty()) {
    for (const auto& dir : scenario_dirs(extra)) {
      const fs::path file = fs::path(dir) / (name_or_path + ".toml");
      if (is_file(file)) return file.string();
    }
  }
  if (looks_like_path) return name_or_path;
  const auto names = shipped_scenarios(extra);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  const std::string guess = closest(name_or_path, names);
  throw ScenarioError(name_or_path + ": no such scenario" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                      ": not a file, and not a shipped scenario (shipped: " + (list.empty() ? "none" : list) + ")");
}

}  // namespace mcbf
