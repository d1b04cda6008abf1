#pragma once
// "did you mean ...?" for error messages: the known name closest to a misspelt one (private to cpp/src).

#include <algorithm>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace mcbf::detail {

/// Levenshtein distance (names are a few characters long).
inline size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The known name closest to `key`, when it is close enough to be a plausible typo (at most a third
/// of it, or two characters, wrong); else "".
template <class Names>
std::string closest(std::string_view key, const Names& known) {
  std::string_view best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (std::string_view k : known) {
    const size_t d = edit_distance(key, k);
    if (d < best_d) best_d = d, best = k;
  }
  const size_t tolerance = std::max<size_t>(2, key.size() / 3);
  return best_d <= tolerance ? std::string(best) : std::string();
}

}  // namespace mcbf::detail
