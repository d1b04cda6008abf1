#include "toml_text.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace mcbf::toml_text {

namespace {

// The order in which keys are written: that of docs/scenario-format.md, so a written-out scenario reads
// like a hand-written one. A name's rank applies wherever it appears; unknown names go last.
constexpr std::string_view kKeyOrder[] = {
    "name", "description", "model", "vehicle", "limits", "initial", "reference", "progress", "detour", "mpc", "safety",
    "simulation", "plant", "sensing", "actuation", "obstacles", "campaign",
    // [vehicle]
    "l1", "l2", "tractor", "trailer", "ahead", "behind", "width",
    // [limits]
    "v_max", "a_max", "psi_max", "delta1_max", "delta2_max", "jerk_max", "omega1_max", "omega2_max",
    // [initial], [reference]
    "start", "lateral_offset", "heading_offset", "longitudinal_offset", "speed", "psi", "initial_speed",
    "transition_length", "stop_at_end", "mode", "segments", "line", "arc_radius", "turn_deg",
    // [progress]
    "blocked_after", "min_progress", "finish_distance", "speed_margin", "max_path_distance", "max_heading_error",
    // [detour]
    "enabled", "offsets", "trigger_depth", "level_sets", "candidates_per_step", "max_curvature", "lookahead",
    "check_period", "margin", "rejoin",
    // [mpc]
    "horizon", "ts", "msttr", "ssttr", "q", "p", "r",
    // [safety]
    "scheme", "period", "gain_form", "state_limits", "state_limit_gains", "slack_weight", "ecbf_gains", "points",
    "gains", "body", "offset", "clearance",
    // [safety.uncertainty]
    "uncertainty", "state", "obstacle_position", "obstacle_radius",
    // [simulation]
    "duration", "substep", "seed",
    // [sensing], [actuation]
    "state_noise", "obstacle_position_noise", "obstacle_radius_noise", "clip", "delay", "drop_probability", "lag",
    "measurement_delay", "monitor",
    // state names in per-state tables
    "x1", "y1", "v", "a", "theta", "delta1", "delta2",
    // [[obstacles]]
    "x", "y", "radius", "vx", "vy", "position_error", "radius_error"};

int rank(std::string_view key) {
  const auto* it = std::find(std::begin(kKeyOrder), std::end(kKeyOrder), key);
  return static_cast<int>(it - std::begin(kKeyOrder));
}

bool is_bare_key(std::string_view key) {
  if (key.empty()) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string key_text(std::string_view key) { return is_bare_key(key) ? std::string(key) : quote(key); }

bool is_array_of_tables(const toml::node& node) {
  const toml::array* a = node.as_array();
  return a && !a->empty() && std::all_of(a->begin(), a->end(), [](const toml::node& n) { return n.is_table(); });
}

/// The keys of a table in writing order.
std::vector<std::string_view> ordered_keys(const toml::table& t) {
  std::vector<std::string_view> keys;
  for (const auto& [k, v] : t) keys.push_back(k.str());
  std::stable_sort(keys.begin(), keys.end(), [](std::string_view a, std::string_view b) {
    const int ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a < b;
  });
  return keys;
}

void inline_value(std::string& out, const toml::node& node);

void inline_table(std::string& out, const toml::table& t) {
  if (t.empty()) {
    out += "{}";
    return;
  }
  out += "{ ";
  bool first = true;
  for (std::string_view k : ordered_keys(t)) {
    if (!first) out += ", ";
    first = false;
    out += key_text(k) + " = ";
    inline_value(out, *t.get(k));
  }
  out += " }";
}

void inline_value(std::string& out, const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: out += quote(node.as_string()->get()); break;
    case toml::node_type::integer: out += std::to_string(node.as_integer()->get()); break;
    case toml::node_type::floating_point: out += format_double(node.as_floating_point()->get()); break;
    case toml::node_type::boolean: out += node.as_boolean()->get() ? "true" : "false"; break;
    case toml::node_type::table: inline_table(out, *node.as_table()); break;
    case toml::node_type::array: {
      const toml::array& a = *node.as_array();
      out += "[";
      for (size_t i = 0; i < a.size(); ++i) {
        if (i) out += ", ";
        inline_value(out, a[i]);
      }
      out += "]";
      break;
    }
    default: {  // dates and times: toml++'s own rendering is valid TOML
      std::ostringstream s;
      s << toml::toml_formatter{node};
      out += s.str();
    }
  }
}

void emit_table(std::string& out, const toml::table& t, const std::string& path, bool root) {
  // Plain keys, written under the header that the caller has written.
  for (std::string_view k : ordered_keys(t)) {
    const toml::node& v = *t.get(k);
    if (v.is_table() || (root && is_array_of_tables(v))) continue;
    out += key_text(k) + " = ";
    if (is_array_of_tables(v)) {  // deeper arrays of tables: inline, one element per line
      out += "[\n";
      for (const toml::node& e : *v.as_array()) {
        out += "  ";
        inline_value(out, e);
        out += ",\n";
      }
      out += "]\n";
    } else {
      inline_value(out, v);
      out += "\n";
    }
  }
  // Sub-tables: a section each; a section with only sub-sections of its own gets no header, except
  // when empty (so that it still exists when read back).
  for (std::string_view k : ordered_keys(t)) {
    const toml::node& v = *t.get(k);
    if (!v.is_table()) continue;
    const toml::table& sub = *v.as_table();
    const std::string sub_path = path.empty() ? key_text(k) : path + "." + key_text(k);
    const bool has_plain =
        sub.empty() || std::any_of(sub.begin(), sub.end(), [](const auto& kv) { return !kv.second.is_table(); });
    if (has_plain) out += (out.empty() ? "[" : "\n[") + sub_path + "]\n";
    emit_table(out, sub, sub_path, false);
  }
  if (!root) return;
  for (std::string_view k : ordered_keys(t)) {
    const toml::node& v = *t.get(k);
    if (!is_array_of_tables(v)) continue;
    for (const toml::node& e : *v.as_array()) {
      out += (out.empty() ? "[[" : "\n[[") + key_text(k) + "]]\n";
      emit_table(out, *e.as_table(), key_text(k), false);
    }
  }
}

/// True when `node` holds tables or arrays nested more than `levels` deep (a scalar: 0 levels).
/// Recursion stops at the limit, so a pathological document cannot exhaust the stack here. toml++
/// limits nested values to 256 but not dotted keys (a.b.c... = 1), so a document can parse that
/// emit() would write back as inline tables too deep to read again.
bool nested_deeper_than(const toml::node& node, int levels) {
  if (!node.is_table() && !node.is_array()) return false;
  if (levels == 0) return true;
  if (const toml::table* t = node.as_table()) {
    for (const auto& [k, v] : *t)
      if (nested_deeper_than(v, levels - 1)) return true;
  } else {
    for (const toml::node& e : *node.as_array())
      if (nested_deeper_than(e, levels - 1)) return true;
  }
  return false;
}

}  // namespace

toml::table parse(std::string_view text, const std::string& source) {
  toml::table doc;
  try {
    doc = toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax error: " << e.description();
    throw ScenarioError(s.str());
  }
  // A scenario is a few levels deep; far deeper is no scenario (and could not be written back).
  if (nested_deeper_than(doc, kMaxDepth))
    throw ScenarioError(source + ": tables and arrays nested deeper than " + std::to_string(kMaxDepth) +
                        " levels (a scenario has at most 4)");
  return doc;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot read the scenario file: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read the scenario file: " + std::strerror(errno));
  return s.str();
}

std::string emit(const toml::table& table) {
  std::string out;
  emit_table(out, table, "", true);
  return out;
}

std::string show(const toml::node& node) {
  if (node.is_table()) return "a table";
  if (is_array_of_tables(node)) return "an array of tables";
  std::string out;
  inline_value(out, node);
  return out;
}

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char fixed[400], sci[64];
  const auto f = std::to_chars(fixed, fixed + sizeof fixed, value, std::chars_format::fixed);
  const auto e = std::to_chars(sci, sci + sizeof sci, value, std::chars_format::scientific);
  std::string_view fs(fixed, static_cast<size_t>(f.ptr - fixed)), es(sci, static_cast<size_t>(e.ptr - sci));
  // Both are the shortest exact forms of their notation; plain decimals read better unless they
  // are much longer (1e-12, 6.02e23).
  std::string out(f.ec == std::errc() && fs.size() <= es.size() + 3 ? fs : es);
  if (out.find_first_of(".eE") == std::string::npos) out += ".0";
  return out;
}

}  // namespace mcbf::toml_text
