#pragma once
// TOML text in and out, for scenario files: toml++ (Debian's libtomlplusplus) reads; a small writer of
// our own writes, because toml++ prints doubles with 17 significant digits (0.2 → 0.20000000000000001)
// and sorts every key alphabetically, which makes written-out scenarios hard to read. The writer gives
// the shortest text that reads back to the same double, and a fixed, readable key order.
// The Python package goes through these functions too (mcbf._core.toml_loads / toml_dumps), so there
// is one TOML reader and one TOML writer in the project.

#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "mcbf/scenario/scenario.hpp"

namespace mcbf::toml_text {

/// Deepest nesting of tables and arrays parse() accepts (toml++ itself allows 256 nested values, but
/// dotted keys nest without limit).
constexpr int kMaxDepth = 64;

/// Parses TOML text. A syntax error throws ScenarioError "SOURCE:LINE:COLUMN: TOML syntax error: ...";
/// a document nested deeper than kMaxDepth throws ScenarioError "SOURCE: ... nested deeper than ...".
toml::table parse(std::string_view text, const std::string& source);

/// The whole content of a file; ScenarioError "PATH: cannot read the scenario file: REASON" otherwise.
std::string read_file(const std::string& path);

/// TOML text for a table: plain keys first, then sub-tables as [a.b] sections, then top-level arrays
/// of tables as [[name]] blocks; arrays of tables deeper down are written inline, one per line.
/// Known scenario keys come in the order of docs/scenario-format.md, others alphabetically.
std::string emit(const toml::table& table);

/// One value on one line, as it would be written in a file (strings quoted, arrays in brackets,
/// tables as "a table"): used to quote a wrong value back in an error message.
std::string show(const toml::node& node);

/// The shortest decimal text that reads back to exactly `value` ("0.2", "1e-06", "3.0", "nan", "inf").
std::string format_double(double value);

}  // namespace mcbf::toml_text
