// The scenario parser: toml++ reads the text; this file checks every key and value against the format
// of docs/scenario-format.md and names the file, the key and the problem when something is wrong. Checks
// that involve two keys (a speed against v_max, a period against ts) come after all keys are read, so
// the order of tables in a file does not matter.

#include "mcbf/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>

#include "did_you_mean.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/search.hpp"
#include "scenario_check.hpp"
#include "toml_text.hpp"

namespace mcbf {

const char* to_string(ModelKind m) { return m == ModelKind::kMsttr ? "msttr" : "ssttr"; }

const char* to_string(SafetyScheme s) {
  switch (s) {
    case SafetyScheme::kMultiCbf: return "multi-cbf";
    case SafetyScheme::kEcbf: return "ecbf";
    case SafetyScheme::kNone: return "none";
  }
  return "?";
}

const char* to_string(GainForm g) { return g == GainForm::kNested ? "nested" : "coefficients"; }
const char* to_string(ReferenceMode m) { return m == ReferenceMode::kProgress ? "progress" : "time"; }
const char* to_string(CoveringKind c) {
  switch (c) {
    case CoveringKind::kFootprint: return "footprint";
    case CoveringKind::kPaper: return "paper";
    case CoveringKind::kPoints: return "points";
  }
  return "?";
}

namespace {

template <class E>
bool lookup(std::string_view name, E& out, std::initializer_list<E> all) {
  for (E e : all)
    if (name == to_string(e)) {
      out = e;
      return true;
    }
  return false;
}

}  // namespace

bool from_string(std::string_view name, ModelKind& out) {
  return lookup(name, out, {ModelKind::kMsttr, ModelKind::kSsttr});
}
bool from_string(std::string_view name, SafetyScheme& out) {
  return lookup(name, out, {SafetyScheme::kMultiCbf, SafetyScheme::kEcbf, SafetyScheme::kNone});
}
bool from_string(std::string_view name, GainForm& out) {
  return lookup(name, out, {GainForm::kNested, GainForm::kCoefficients});
}
bool from_string(std::string_view name, CoveringKind& out) {
  return lookup(name, out, {CoveringKind::kFootprint, CoveringKind::kPaper, CoveringKind::kPoints});
}
bool from_string(std::string_view name, ReferenceMode& out) {
  return lookup(name, out, {ReferenceMode::kProgress, ReferenceMode::kTime});
}

namespace {

using toml_text::format_double;
using toml_text::show;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHalfPi = 1.57079632679489661923;

// The deepest relative degree of a point barrier (the MSTTR's tractor rear axle: 3); a body's gains
// are given per degree up to it.
constexpr size_t kMaxPointDegree = 3;
// The MSTTR's articulation ψ has relative degree 2 (ψ̇ depends on δ1, δ2; ω enters ψ̈), the deepest of
// the state-limit barriers, so that many nested gains are needed.
constexpr size_t kStateLimitLevels = 2;
// Only this MPC horizon is compiled in (the MPC's sizes are template parameters).
constexpr int kCompiledHorizon = 5;
/// Upper end of the qp_max_iterations keys: beyond this a "cap" no longer bounds a real-time step.
constexpr int64_t kMaxQpIterations = 10000;

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string item(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

using detail::closest;

std::string join(const std::vector<std::string_view>& names, const char* quote = "") {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + std::string(quote) + std::string(names[i]) + quote;
  return out;
}

/// A bound as people write it: "0", "1.5", "pi/2" read better than "0.0" in a message.
std::string bound_text(double v) {
  if (v == std::round(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  return format_double(v);
}

/// An allowed interval of a number. Every number must also be finite.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_closed = true, hi_closed = true;
  const char* text = nullptr;  ///< how to say it, when the interval alone would read badly

  bool contains(double v) const {
    return std::isfinite(v) && (lo_closed ? v >= lo : v > lo) && (hi_closed ? v <= hi : v < hi);
  }
  std::string describe() const {
    if (text) return text;
    if (lo == -kInf && hi == kInf) return "a finite number";
    if (hi == kInf) return std::string("a finite number ") + (lo_closed ? ">= " : "> ") + bound_text(lo);
    if (lo == -kInf) return std::string("a number ") + (hi_closed ? "<= " : "< ") + bound_text(hi);
    return std::string("a number in ") + (lo_closed ? "[" : "(") + bound_text(lo) + ", " + bound_text(hi) +
           (hi_closed ? "]" : ")");
  }
};

constexpr Range kFinite{};
constexpr Range kPositive{0.0, kInf, false, true};
constexpr Range kNonNegative{0.0, kInf, true, true};
constexpr Range kAngleLimit{0.0, kHalfPi, false, false,
                            "a number > 0 and < pi/2 [rad]"};  // steering/articulation limits: tan must stay finite

/// Reads values out of toml++ nodes and reports problems in one format:
/// "SOURCE: KEY = VALUE: expected WHAT" or "SOURCE: KEY: PROBLEM".
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw ScenarioError(source_ + ": " + key + ": " + problem);
  }
  [[noreturn]] void fail_value(const std::string& key, const std::string& value, const std::string& expected) const {
    throw ScenarioError(source_ + ": " + key + " = " + value + ": expected " + expected);
  }
  [[noreturn]] void fail_value(const std::string& key, const toml::node& value, const std::string& expected) const {
    fail_value(key, show(value), expected);
  }

  /// Every key of `t` must be one of `known`; `what` names the table in the message ("[vehicle]").
  void known_keys(const toml::table& t, const std::string& path, std::initializer_list<std::string_view> known,
                  const std::string& what) const {
    const std::vector<std::string_view> names(known);
    for (const auto& [k, v] : t) {
      if (std::find(names.begin(), names.end(), k.str()) != names.end()) continue;
      const std::string guess = closest(k.str(), names);
      fail(child(path, k.str()), "unknown key" +
                                     (guess.empty() ? std::string() : " (did you mean \"" + guess + "\"?)") +
                                     "; the keys of " + what + " are: " + join(names));
    }
  }

  /// The sub-table `key` of `t`, or nullptr when absent; an error when it is something else.
  const toml::table* table(const toml::table& t, const std::string& path, std::string_view key) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail_value(child(path, key), *n, "a table");
    return n->as_table();
  }

  double to_number(const toml::node& n, const std::string& key, const Range& range) const {
    double v;
    if (const auto* i = n.as_integer())
      v = static_cast<double>(i->get());  // TOML tells 3 from 3.0; a physical quantity should not care
    else if (const auto* f = n.as_floating_point()) v = f->get();
    else fail_value(key, n, range.describe());
    if (!range.contains(v)) fail_value(key, n, range.describe());
    return v;
  }

  /// Reads `key` into `out` when present (else `out` keeps its default).
  bool number(const toml::table& t, const std::string& path, std::string_view key, double& out,
              const Range& range) const {
    const toml::node* n = t.get(key);
    if (!n) return false;
    out = to_number(*n, child(path, key), range);
    return true;
  }

  void optional_number(const toml::table& t, const std::string& path, std::string_view key, std::optional<double>& out,
                       const Range& range) const {
    double v = 0.0;
    if (number(t, path, key, v, range)) out = v;
  }

  void required_number(const toml::table& t, const std::string& path, std::string_view key, double& out,
                       const Range& range, const std::string& why) const {
    if (!number(t, path, key, out, range)) fail(child(path, key), "missing; " + why);
  }

  /// A list of numbers; `length` > 0 demands exactly that many (`why` says why), else at least `min_length`.
  void numbers(const toml::table& t, const std::string& path, std::string_view key, std::vector<double>& out,
               size_t length, size_t min_length, const Range& range, const std::string& why) const {
    const toml::node* n = t.get(key);
    if (!n) return;
    const std::string k = child(path, key);
    const toml::array* a = n->as_array();
    if (!a) {
      if (length) fail_value(k, *n, "a list of " + std::to_string(length) + " numbers (" + why + ")");
      fail_value(k, *n, "a list of numbers");
    }
    if (length && a->size() != length)
      fail_value(
          k, *n,
          "a list of " + std::to_string(length) + " numbers, got " + std::to_string(a->size()) + " (" + why + ")");
    if (!length && a->size() < min_length)
      fail_value(k, *n, "a list of at least " + std::to_string(min_length) + " numbers (" + why + ")");
    out.clear();
    for (size_t i = 0; i < a->size(); ++i) out.push_back(to_number((*a)[i], item(k, i), range));
  }

  template <size_t N>
  void fixed_numbers(const toml::table& t, const std::string& path, std::string_view key, std::array<double, N>& out,
                     const Range& range, const std::string& why) const {
    std::vector<double> v;
    numbers(t, path, key, v, N, N, range, why);
    if (!v.empty()) std::copy(v.begin(), v.end(), out.begin());
  }

  /// An integer in [low, high] (a TOML integer: 3.0 is refused, a count is not a measurement).
  void integer(const toml::table& t, const std::string& path, std::string_view key, int& out, int64_t low,
               int64_t high) const {
    const toml::node* n = t.get(key);
    if (!n) return;
    const auto* i = n->as_integer();
    const std::string expected = "an integer in [" + std::to_string(low) + ", " + std::to_string(high) + "]";
    if (!i || i->get() < low || i->get() > high) fail_value(child(path, key), *n, expected);
    out = static_cast<int>(i->get());
  }

  void boolean(const toml::table& t, const std::string& path, std::string_view key, bool& out) const {
    const toml::node* n = t.get(key);
    if (!n) return;
    if (!n->is_boolean()) fail_value(child(path, key), *n, "true or false");
    out = n->as_boolean()->get();
  }

  bool string(const toml::table& t, const std::string& path, std::string_view key, std::string& out) const {
    const toml::node* n = t.get(key);
    if (!n) return false;
    if (!n->is_string()) fail_value(child(path, key), *n, "a string");
    out = n->as_string()->get();
    return true;
  }

  /// An enumeration given by name; the message lists the allowed names.
  template <class E>
  void choice(const toml::table& t, const std::string& path, std::string_view key, E& out,
              std::initializer_list<E> all) const {
    const toml::node* n = t.get(key);
    if (!n) return;
    std::vector<std::string_view> names;
    for (E e : all) names.push_back(to_string(e));
    const std::string expected = "one of " + join(names, "\"");
    if (!n->is_string()) fail_value(child(path, key), *n, expected);
    if (!from_string(n->as_string()->get(), out)) fail_value(child(path, key), *n, expected);
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

/// n when a / b is a whole number n >= 1 (to rounding), else 0.
long whole_ratio(double a, double b) {
  const double ratio = a / b;
  if (!(ratio <= 1e9)) return 0;  // no sane ratio of periods is larger, and the cast below stays defined
  const double n = std::round(ratio);
  return (n >= 1.0 && std::abs(ratio - n) <= 1e-9 * n) ? static_cast<long>(n) : 0;
}

void read_footprint(const Reader& r, const toml::table& t, const std::string& path, Footprint& f) {
  r.known_keys(t, path, {"ahead", "behind", "width"}, "[" + path + "]");
  r.number(t, path, "ahead", f.ahead, kFinite);
  r.number(t, path, "behind", f.behind, kFinite);
  r.number(t, path, "width", f.width, kPositive);
  if (!(f.ahead + f.behind > 0))
    r.fail_value(child(path, "ahead"), format_double(f.ahead),
                 "ahead + behind > 0 (behind = " + format_double(f.behind) + "): the rectangle has no length");
}

void read_vehicle(const Reader& r, const toml::table& root, MsttrParams& v) {
  if (const toml::table* t = r.table(root, "", "vehicle")) {
    r.known_keys(*t, "vehicle", {"l1", "l2", "tractor", "trailer"}, "[vehicle]");
    r.number(*t, "vehicle", "l1", v.l1, kPositive);
    r.number(*t, "vehicle", "l2", v.l2, kPositive);
    if (const toml::table* f = r.table(*t, "vehicle", "tractor")) read_footprint(r, *f, "vehicle.tractor", v.tractor);
    if (const toml::table* f = r.table(*t, "vehicle", "trailer")) read_footprint(r, *f, "vehicle.trailer", v.trailer);
  }
  if (const toml::table* t = r.table(root, "", "limits")) {
    MsttrLimits& l = v.limits;
    r.known_keys(*t, "limits",
                 {"v_max", "a_max", "psi_max", "delta1_max", "delta2_max", "jerk_max", "omega1_max", "omega2_max"},
                 "[limits]");
    r.number(*t, "limits", "v_max", l.v_max, kPositive);
    r.number(*t, "limits", "a_max", l.a_max, kPositive);
    r.number(*t, "limits", "psi_max", l.psi_max, kAngleLimit);
    r.number(*t, "limits", "delta1_max", l.delta1_max, kAngleLimit);
    r.number(*t, "limits", "delta2_max", l.delta2_max, kAngleLimit);
    r.number(*t, "limits", "jerk_max", l.jerk_max, kPositive);
    r.number(*t, "limits", "omega1_max", l.omega1_max, kPositive);
    r.number(*t, "limits", "omega2_max", l.omega2_max, kPositive);
  }
}

void read_initial(const Reader& r, const toml::table& root, InitialSpec& in) {
  const toml::table* t = r.table(root, "", "initial");
  if (!t) return;
  r.known_keys(*t, "initial", {"lateral_offset", "heading_offset", "longitudinal_offset", "speed", "psi"}, "[initial]");
  r.number(*t, "initial", "lateral_offset", in.lateral_offset, kFinite);
  r.number(*t, "initial", "heading_offset", in.heading_offset, kFinite);
  r.number(*t, "initial", "longitudinal_offset", in.longitudinal_offset, kFinite);
  r.optional_number(*t, "initial", "speed", in.speed, kNonNegative);
  r.optional_number(*t, "initial", "psi", in.psi, kFinite);
}

void read_segment(const Reader& r, const toml::node& n, const std::string& path, PathSegmentSpec& seg) {
  const std::string forms = "{ line = LENGTH } or { arc_radius = RADIUS, turn_deg = ANGLE }";
  if (!n.is_table()) r.fail_value(path, n, "a segment " + forms);
  const toml::table& t = *n.as_table();
  r.known_keys(t, path, {"line", "arc_radius", "turn_deg"}, "a segment");
  const bool line = t.contains("line"), radius = t.contains("arc_radius"), turn = t.contains("turn_deg");
  if (line && (radius || turn))
    r.fail(path, std::string("both line and ") + (radius ? "arc_radius" : "turn_deg") + " given; a segment is either " +
                     forms);
  if (!line && !radius && !turn) r.fail(path, "empty segment; expected " + forms);
  if (line) {
    r.number(t, path, "line", seg.line, kPositive);
    return;
  }
  r.required_number(t, path, "arc_radius", seg.arc_radius, kPositive, "an arc needs arc_radius and turn_deg");
  r.required_number(t, path, "turn_deg", seg.turn_deg, kFinite, "an arc needs arc_radius and turn_deg");
  if (seg.turn_deg == 0.0 || std::abs(seg.turn_deg) > 360.0)
    r.fail_value(child(path, "turn_deg"), *t.get("turn_deg"),
                 "a number in [-360, 360] other than 0 (degrees, positive = left; use a line for no turn)");
}

void read_reference(const Reader& r, const toml::table& root, ReferenceSpec& ref) {
  const std::string example = "e.g. [reference] segments = [{ line = 30.0 }]";
  const toml::table* t = r.table(root, "", "reference");
  if (!t) r.fail("reference.segments", "missing; a scenario needs a reference path, " + example);
  r.known_keys(*t, "reference",
               {"start", "speed", "initial_speed", "transition_length", "stop_at_end", "mode", "segments"},
               "[reference]");
  r.fixed_numbers(*t, "reference", "start", ref.start, kFinite, "x [m], y [m], heading [rad]");
  r.number(*t, "reference", "speed", ref.speed, kPositive);
  r.number(*t, "reference", "initial_speed", ref.initial_speed, kNonNegative);
  r.number(*t, "reference", "transition_length", ref.transition_length, kNonNegative);
  r.boolean(*t, "reference", "stop_at_end", ref.stop_at_end);
  r.choice(*t, "reference", "mode", ref.mode, {ReferenceMode::kProgress, ReferenceMode::kTime});
  const toml::node* n = t->get("segments");
  if (!n) r.fail("reference.segments", "missing; a scenario needs a reference path, " + example);
  const toml::array* a = n->as_array();
  if (!a) r.fail_value("reference.segments", *n, "a list of segments, " + example);
  if (a->empty()) r.fail_value("reference.segments", *n, "at least one segment, " + example);
  ref.segments.assign(a->size(), PathSegmentSpec{});
  for (size_t i = 0; i < a->size(); ++i) read_segment(r, (*a)[i], item("reference.segments", i), ref.segments[i]);
}

void read_weights(const Reader& r, const toml::table& mpc, std::string_view model, size_t nx, size_t nu,
                  MpcWeights& w) {
  const std::string path = child("mpc", model);
  const toml::table* t = r.table(mpc, "mpc", model);
  if (!t) return;
  r.known_keys(*t, path, {"q", "p", "r"}, "[" + path + "]");
  const std::string states = "one weight per state of the " + std::string(model) + " model";
  const std::string inputs = "one weight per input of the " + std::string(model) + " model";
  r.numbers(*t, path, "q", w.q, nx, nx, kNonNegative, states);
  r.numbers(*t, path, "p", w.p, nx, nx, kNonNegative, states);
  r.numbers(*t, path, "r", w.r, nu, nu, kPositive, inputs);
}

void read_progress(const Reader& r, const toml::table& root, ProgressSpec& p) {
  const toml::table* t = r.table(root, "", "progress");
  if (!t) return;
  r.known_keys(
      *t, "progress",
      {"blocked_after", "min_progress", "finish_distance", "speed_margin", "max_path_distance", "max_heading_error"},
      "[progress]");
  r.number(*t, "progress", "blocked_after", p.blocked_after, kPositive);
  r.number(*t, "progress", "min_progress", p.min_progress, kPositive);
  r.number(*t, "progress", "finish_distance", p.finish_distance, kPositive);
  r.number(*t, "progress", "speed_margin", p.speed_margin, kNonNegative);
  r.number(*t, "progress", "max_path_distance", p.max_path_distance, kPositive);
  r.number(*t, "progress", "max_heading_error", p.max_heading_error, kPositive);
}

void read_detour(const Reader& r, const toml::table& root, DetourSpec& d) {
  const toml::table* t = r.table(root, "", "detour");
  if (!t) return;
  r.known_keys(*t, "detour",
               {"enabled", "offsets", "trigger_depth", "level_sets", "candidates_per_step", "max_curvature",
                "lookahead", "check_period", "margin", "rejoin", "deferred"},
               "[detour]");
  r.boolean(*t, "detour", "enabled", d.enabled);
  r.numbers(*t, "detour", "offsets", d.offsets, 0, 1, kPositive, "lateral offsets to try [m]");
  r.number(*t, "detour", "trigger_depth", d.trigger_depth, kNonNegative);
  r.boolean(*t, "detour", "level_sets", d.level_sets);
  r.integer(*t, "detour", "candidates_per_step", d.candidates_per_step, 1, 100);
  r.number(*t, "detour", "max_curvature", d.max_curvature, kPositive);
  r.number(*t, "detour", "lookahead", d.lookahead, kPositive);
  r.number(*t, "detour", "check_period", d.check_period, kPositive);
  r.number(*t, "detour", "margin", d.margin, kNonNegative);
  r.number(*t, "detour", "rejoin", d.rejoin, kPositive);
  r.boolean(*t, "detour", "deferred", d.deferred);
}

void read_mpc(const Reader& r, const toml::table& root, MpcSpec& mpc) {
  const toml::table* t = r.table(root, "", "mpc");
  if (!t) return;
  r.known_keys(*t, "mpc", {"horizon", "ts", "qp_max_iterations", "msttr", "ssttr"}, "[mpc]");
  if (const toml::node* n = t->get("horizon")) {
    const auto* i = n->as_integer();
    if (!i || i->get() != kCompiledHorizon)
      r.fail_value("mpc.horizon", *n,
                   std::to_string(kCompiledHorizon) + ": only a horizon of " + std::to_string(kCompiledHorizon) +
                       " steps is compiled in (the MPC's sizes are template parameters)");
    mpc.horizon = static_cast<int>(i->get());
  }
  r.number(*t, "mpc", "ts", mpc.ts, kPositive);
  r.integer(*t, "mpc", "qp_max_iterations", mpc.qp_max_iterations, 1, kMaxQpIterations);
  read_weights(r, *t, "msttr", Msttr::kNx, Msttr::kNu, mpc.msttr);
  read_weights(r, *t, "ssttr", Ssttr::kNx, Ssttr::kNu, mpc.ssttr);
}

/// One body's gains: a list (its length is the degree it is for) or a table of lists by degree,
/// { 2 = [1, 2], 3 = [1, 2, 2] }. A degree not given keeps its default.
void read_body_gains(const Reader& r, const toml::table& t, const std::string& path, std::string_view body,
                     DegreeGains& g) {
  const toml::node* n = t.get(body);
  if (!n) return;
  const std::string k = child(path, body);
  const std::string why = "one gain per derivative: a list's length is the relative degree of the points it is for";
  auto one = [&](const toml::table& holder, std::string_view key, const std::string& key_path, size_t degree) {
    std::vector<double> v;
    r.numbers(holder, key_path, key, v, degree, 1, kPositive,
              degree ? "a point of relative degree " + std::to_string(degree) + " takes one gain per derivative" : why);
    if (v.size() > kMaxPointDegree)
      r.fail_value(child(key_path, key), *holder.get(key),
                   "at most " + std::to_string(kMaxPointDegree) +
                       " gains (the deepest point barrier has relative degree " + std::to_string(kMaxPointDegree) +
                       ")");
    g.set(v);
  };
  if (n->is_array()) return one(t, body, path, 0);
  const toml::table* by = n->as_table();
  if (!by) r.fail_value(k, *n, "a list of gains, or a table of lists by relative degree { 2 = [...], 3 = [...] }");
  r.known_keys(*by, k, {"1", "2", "3"}, "[" + k + "] (relative degrees)");
  for (const auto& [degree, v] : *by) {
    (void)v;
    one(*by, degree.str(), k, static_cast<size_t>(degree.str()[0] - '0'));
  }
}

void read_gains(const Reader& r, const toml::table& gains, std::string_view model, BodyGains& g) {
  const std::string path = child("safety.gains", model);
  const toml::table* t = r.table(gains, "safety.gains", model);
  if (!t) return;
  r.known_keys(*t, path, {"tractor", "trailer"}, "[" + path + "]");
  read_body_gains(r, *t, path, "tractor", g.tractor);
  read_body_gains(r, *t, path, "trailer", g.trailer);
}

/// [safety] covering: "footprint" | "paper" | "points", or a table (the footprint covering with
/// its settings). Resolved by resolve_covering() (scenario/covering.hpp) once the vehicle is known.
void read_covering(const Reader& r, const toml::table& safety, CoveringSpec& c, bool& given) {
  const toml::node* n = safety.get("covering");
  given = n != nullptr;
  if (!n) return;
  const std::string path = "safety.covering";
  if (n->is_string()) {
    r.choice(safety, "safety", "covering", c.kind,
             {CoveringKind::kFootprint, CoveringKind::kPaper, CoveringKind::kPoints});
    return;
  }
  const toml::table* t = n->as_table();
  if (!t)
    r.fail_value(path, *n,
                 "\"footprint\", \"paper\", \"points\" or a table { discs = \"auto\" | N, tolerance, margin }");
  c.kind = CoveringKind::kFootprint;
  r.known_keys(*t, path, {"discs", "tolerance", "margin"}, "[safety.covering]");
  r.number(*t, path, "tolerance", c.tolerance, kPositive);
  r.number(*t, path, "margin", c.margin, kNonNegative);
  const toml::node* discs = t->get("discs");
  if (!discs) return;
  const std::string expected = "\"auto\", a number of discs per body in [1, " + std::to_string(kMaxCoveringDiscs) +
                               "], or { tractor = N, trailer = M }";
  auto count = [&](const toml::node& v, const std::string& key) {
    if (const auto* str = v.as_string()) {
      if (str->get() == "auto") return 0;
      r.fail_value(key, v, expected);
    }
    const auto* i = v.as_integer();
    if (!i || i->get() < 1 || i->get() > kMaxCoveringDiscs) r.fail_value(key, v, expected);
    return static_cast<int>(i->get());
  };
  if (const toml::table* per_body = discs->as_table()) {
    r.known_keys(*per_body, path + ".discs", {"tractor", "trailer"}, "[safety.covering.discs]");
    if (const toml::node* v = per_body->get("tractor")) c.tractor_discs = count(*v, path + ".discs.tractor");
    if (const toml::node* v = per_body->get("trailer")) c.trailer_discs = count(*v, path + ".discs.trailer");
  } else {
    c.tractor_discs = c.trailer_discs = count(*discs, path + ".discs");
  }
}

void read_point(const Reader& r, const toml::node& n, const std::string& path, BarrierPointSpec& p) {
  if (!n.is_table()) r.fail_value(path, n, "a table { body = \"tractor\" | \"trailer\", offset = M, clearance = M }");
  const toml::table& t = *n.as_table();
  r.known_keys(t, path, {"body", "offset", "clearance"}, "[[safety.points]]");
  const toml::node* body = t.get("body");
  if (!body) r.fail(child(path, "body"), "missing; a barrier point needs body = \"tractor\" or \"trailer\"");
  const auto* name = body->as_string();
  if (name && name->get() == "tractor") p.body = Body::kTractor;
  else if (name && name->get() == "trailer") p.body = Body::kTrailer;
  else r.fail_value(child(path, "body"), *body, "one of \"tractor\", \"trailer\"");
  const BarrierPointSpec paper = paper_points()[p.body == Body::kTractor ? 0 : 1];
  p.offset = 0.0;
  p.clearance = paper.clearance;  // the paper's ρ of that body unless given
  r.number(t, path, "offset", p.offset, kFinite);
  r.number(t, path, "clearance", p.clearance, kPositive);
}

// Every state name of either model: a table of per-state numbers may name any (a scenario runs with
// either model; a state the model does not have is not used).
constexpr std::array<std::string_view, 8> kStateNames = {"x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"};

void read_per_state(const Reader& r, const toml::table& parent, const std::string& path, std::string_view key,
                    PerState& out, const Range& range) {
  const toml::table* t = r.table(parent, path, key);
  if (!t) return;
  const std::string p = child(path, key);
  r.known_keys(*t, p, {"x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"}, "[" + p + "] (state names)");
  out.values.clear();
  for (std::string_view name : kStateNames) {
    double v = 0.0;
    if (r.number(*t, p, name, v, range)) out.values.emplace_back(std::string(name), v);
  }
}

void read_interval(const Reader& r, const toml::table& t, const std::string& path, std::string_view key,
                   std::optional<std::array<double, 2>>& out) {
  std::array<double, 2> v{};
  if (!t.contains(key)) return;
  r.fixed_numbers(t, path, key, v, kPositive, "[low, high] [m]");
  if (!(v[0] <= v[1])) r.fail_value(child(path, key), *t.get(key), "[low, high] with low <= high");
  out = v;
}

void read_uncertainty(const Reader& r, const toml::table& safety, UncertaintySpec& u) {
  const toml::table* t = r.table(safety, "safety", "uncertainty");
  if (!t) return;
  const std::string p = "safety.uncertainty";
  r.known_keys(*t, p,
               {"l1", "l2", "state", "obstacle_position", "obstacle_radius", "delay", "measurement_delay", "footprint",
                "monitor"},
               "[safety.uncertainty]");
  read_interval(r, *t, p, "l1", u.l1);
  read_interval(r, *t, p, "l2", u.l2);
  read_per_state(r, *t, p, "state", u.state, kNonNegative);
  r.number(*t, p, "obstacle_position", u.obstacle_position, kNonNegative);
  r.number(*t, p, "obstacle_radius", u.obstacle_radius, kNonNegative);
  r.number(*t, p, "delay", u.delay, kNonNegative);
  r.number(*t, p, "measurement_delay", u.measurement_delay, kNonNegative);
  r.number(*t, p, "footprint", u.footprint, kNonNegative);
  r.boolean(*t, p, "monitor", u.monitor);
}

/// safety.backup = true | false, or [safety.backup] { enabled, horizon, stop_speed, substep }.
void read_backup(const Reader& r, const toml::table& safety, BackupSpec& b) {
  const toml::node* n = safety.get("backup");
  if (!n) return;
  if (n->is_boolean()) {
    r.boolean(safety, "safety", "backup", b.enabled);
    return;
  }
  const toml::table* t = n->as_table();
  if (!t) r.fail_value("safety.backup", *n, "true, false or a table { enabled, horizon, stop_speed, substep }");
  const std::string path = "safety.backup";
  r.known_keys(*t, path, {"enabled", "horizon", "stop_speed", "substep"}, "[safety.backup]");
  r.boolean(*t, path, "enabled", b.enabled);
  r.number(*t, path, "horizon", b.horizon, kPositive);
  r.number(*t, path, "stop_speed", b.stop_speed, kPositive);
  r.number(*t, path, "substep", b.substep, kNonNegative);
}

void read_safety(const Reader& r, const toml::table& root, SafetySpec& s) {
  const toml::table* t = r.table(root, "", "safety");
  if (!t) return;
  r.known_keys(
      *t, "safety",
      {"scheme", "period", "gain_form", "state_limits", "state_limit_gains", "slack_weight", "qp_max_iterations",
       "covering", "points", "gains", "ecbf_gains", "speed_weight", "uncertainty", "backup"},
      "[safety]");
  bool covering_given = false;
  read_covering(r, *t, s.covering, covering_given);
  if (t->contains("points")) {
    if (covering_given && s.covering.kind != CoveringKind::kPoints)
      r.fail_value("safety.covering", std::string("\"") + to_string(s.covering.kind) + "\"",
                   "\"points\" (or no key) with [[safety.points]] given: the points are the covering");
    s.covering.kind = CoveringKind::kPoints;
  } else if (covering_given && s.covering.kind == CoveringKind::kPoints) {
    r.fail("safety.covering", "\"points\" needs [[safety.points]]");
  }
  r.choice(*t, "safety", "scheme", s.scheme, {SafetyScheme::kMultiCbf, SafetyScheme::kEcbf, SafetyScheme::kNone});
  r.number(*t, "safety", "period", s.period, kNonNegative);
  r.choice(*t, "safety", "gain_form", s.gain_form, {GainForm::kNested, GainForm::kCoefficients});
  r.boolean(*t, "safety", "state_limits", s.state_limits);
  r.numbers(*t, "safety", "state_limit_gains", s.state_limit_gains, 0, kStateLimitLevels, kPositive,
            "one per level of the deepest state-limit barrier: |psi| has relative degree 2");
  r.number(*t, "safety", "slack_weight", s.slack_weight, kPositive);
  r.number(*t, "safety", "speed_weight", s.speed_weight, kNonNegative);
  r.integer(*t, "safety", "qp_max_iterations", s.qp_max_iterations, 1, kMaxQpIterations);
  r.numbers(*t, "safety", "ecbf_gains", s.ecbf_gains, 2, 2, kPositive,
            "[k0, k1] of h'' + k1 h' + k0 h >= 0: the ECBF barrier has relative degree 2");
  if (const toml::node* n = t->get("points")) {
    const toml::array* a = n->as_array();
    if (!a) r.fail_value("safety.points", *n, "an array of tables [[safety.points]]");
    if (a->empty())
      r.fail_value("safety.points", *n, "at least one barrier point (scheme = \"none\" runs without a filter)");
    s.points.assign(a->size(), BarrierPointSpec{});
    for (size_t i = 0; i < a->size(); ++i) read_point(r, (*a)[i], item("safety.points", i), s.points[i]);
  }
  if (const toml::table* g = r.table(*t, "safety", "gains")) {
    r.known_keys(*g, "safety.gains", {"msttr", "ssttr"}, "[safety.gains]");
    read_gains(r, *g, "msttr", s.msttr_gains);
    read_gains(r, *g, "ssttr", s.ssttr_gains);
  }
  read_uncertainty(r, *t, s.uncertainty);
  read_backup(r, *t, s.backup);
}

void read_simulation(const Reader& r, const toml::table& root, SimulationSpec& sim) {
  const toml::table* t = r.table(root, "", "simulation");
  if (!t) return;
  r.known_keys(*t, "simulation", {"duration", "substep", "seed"}, "[simulation]");
  r.number(*t, "simulation", "duration", sim.duration, kPositive);
  r.number(*t, "simulation", "substep", sim.substep, kPositive);
  if (const toml::node* n = t->get("seed")) {
    const auto* i = n->as_integer();
    if (!i || i->get() < 0) r.fail_value("simulation.seed", *n, "an integer >= 0");
    sim.seed = i->get();
  }
}

void read_plant(const Reader& r, const toml::table& root, const MsttrParams& vehicle, PlantSpec& p) {
  const toml::table* t = r.table(root, "", "plant");
  if (!t) return;
  r.known_keys(*t, "plant", {"l1", "l2", "tractor", "trailer"}, "[plant]");
  r.optional_number(*t, "plant", "l1", p.l1, kPositive);
  r.optional_number(*t, "plant", "l2", p.l2, kPositive);
  // A footprint given here replaces the controller's: the keys it leaves out keep [vehicle]'s values.
  if (const toml::table* f = r.table(*t, "plant", "tractor")) {
    p.tractor = vehicle.tractor;
    read_footprint(r, *f, "plant.tractor", *p.tractor);
  }
  if (const toml::table* f = r.table(*t, "plant", "trailer")) {
    p.trailer = vehicle.trailer;
    read_footprint(r, *f, "plant.trailer", *p.trailer);
  }
}

void read_sensing(const Reader& r, const toml::table& root, SensingSpec& s) {
  const toml::table* t = r.table(root, "", "sensing");
  if (!t) return;
  r.known_keys(*t, "sensing",
               {"state_noise", "obstacle_position_noise", "obstacle_radius_noise", "clip", "delay", "drop_probability"},
               "[sensing]");
  read_per_state(r, *t, "sensing", "state_noise", s.state_noise, kNonNegative);
  r.number(*t, "sensing", "obstacle_position_noise", s.obstacle_position_noise, kNonNegative);
  r.number(*t, "sensing", "obstacle_radius_noise", s.obstacle_radius_noise, kNonNegative);
  r.number(*t, "sensing", "clip", s.clip, kPositive);
  r.number(*t, "sensing", "delay", s.delay, kNonNegative);
  r.number(*t, "sensing", "drop_probability", s.drop_probability, Range{0.0, 1.0, true, false});
}

void read_actuation(const Reader& r, const toml::table& root, ActuationSpec& a) {
  const toml::table* t = r.table(root, "", "actuation");
  if (!t) return;
  r.known_keys(*t, "actuation", {"delay", "lag"}, "[actuation]");
  r.number(*t, "actuation", "delay", a.delay, kNonNegative);
  r.number(*t, "actuation", "lag", a.lag, kNonNegative);
}

/// One [[obstacles]] entry: shape = "disc" (the default), "box", "segment" or "polygon".
Obstacle read_obstacle(const Reader& r, const toml::table& t, const std::string& path) {
  std::string shape = "disc";
  r.string(t, path, "shape", shape);
  Obstacle o;
  if (shape == "disc") {
    r.known_keys(t, path, {"shape", "x", "y", "radius", "vx", "vy", "position_error", "radius_error"},
                 "[[obstacles]] of shape \"disc\"");
    const std::string why = "a disc needs x, y and radius";
    r.required_number(t, path, "x", o.x, kFinite, why);
    r.required_number(t, path, "y", o.y, kFinite, why);
    r.required_number(t, path, "radius", o.radius, kPositive, why);
  } else if (shape == "box") {
    r.known_keys(t, path,
                 {"shape", "x", "y", "heading", "length", "width", "radius", "vx", "vy", "yaw_rate", "position_error",
                  "radius_error"},
                 "[[obstacles]] of shape \"box\"");
    const std::string why = "a box needs x, y, length and width (heading [rad], radius: a rounding, optional)";
    double x = 0, y = 0, heading = 0, length = 0, width = 0, radius = 0, yaw_rate = 0;
    r.required_number(t, path, "x", x, kFinite, why);
    r.required_number(t, path, "y", y, kFinite, why);
    r.number(t, path, "heading", heading, kFinite);
    r.required_number(t, path, "length", length, kPositive, why);
    r.required_number(t, path, "width", width, kPositive, why);
    r.number(t, path, "radius", radius, kNonNegative);
    r.number(t, path, "yaw_rate", yaw_rate, kFinite);
    o = Obstacle::box(x, y, heading, length, width, 0.0, 0.0, yaw_rate);
    o.radius = radius;
  } else if (shape == "segment") {
    r.known_keys(t, path, {"shape", "x0", "y0", "x1", "y1", "thickness", "vx", "vy", "position_error", "radius_error"},
                 "[[obstacles]] of shape \"segment\"");
    const std::string why = "a segment (a wall) needs its ends x0, y0, x1, y1 (thickness optional, 0: a line)";
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0, thickness = 0;
    r.required_number(t, path, "x0", x0, kFinite, why);
    r.required_number(t, path, "y0", y0, kFinite, why);
    r.required_number(t, path, "x1", x1, kFinite, why);
    r.required_number(t, path, "y1", y1, kFinite, why);
    r.number(t, path, "thickness", thickness, kNonNegative);
    if (x0 == x1 && y0 == y1) r.fail(path, "the segment's ends (x0, y0) and (x1, y1) are the same point");
    o = Obstacle::segment(x0, y0, x1, y1, thickness);
  } else if (shape == "polygon") {
    r.known_keys(t, path, {"shape", "vertices", "radius", "vx", "vy", "yaw_rate", "position_error", "radius_error"},
                 "[[obstacles]] of shape \"polygon\"");
    const toml::node* n = t.get("vertices");
    const std::string expected = "a list of 3 to " + std::to_string(kMaxShapeVertices) +
                                 " points [x, y], counter-clockwise, of a convex polygon";
    if (!n) r.fail(child(path, "vertices"), "missing; a polygon needs its vertices (" + expected + ")");
    const toml::array* a = n->as_array();
    if (!a || a->size() < 3 || a->size() > static_cast<size_t>(kMaxShapeVertices))
      r.fail_value(child(path, "vertices"), *n, expected);
    Point2<double> world[kMaxShapeVertices];
    for (size_t i = 0; i < a->size(); ++i) {
      const std::string k = item(child(path, "vertices"), i);
      const toml::array* xy = (*a)[i].as_array();
      if (!xy || xy->size() != 2) r.fail_value(k, (*a)[i], "a point [x, y]");
      world[i] = {r.to_number((*xy)[0], k + "[0]", kFinite), r.to_number((*xy)[1], k + "[1]", kFinite)};
    }
    double radius = 0, yaw_rate = 0;
    r.number(t, path, "radius", radius, kNonNegative);
    r.number(t, path, "yaw_rate", yaw_rate, kFinite);
    o = Obstacle::polygon(world, static_cast<int>(a->size()));
    o.radius = radius;
    o.yaw_rate = yaw_rate;
  } else {
    r.fail_value(child(path, "shape"), "\"" + shape + "\"", "one of \"disc\", \"box\", \"segment\", \"polygon\"");
  }
  r.number(t, path, "vx", o.vx, kFinite);
  r.number(t, path, "vy", o.vy, kFinite);
  // Its own declared error bounds (absent: [safety.uncertainty] obstacle_position, obstacle_radius).
  r.number(t, path, "position_error", o.position_error, kNonNegative);
  r.number(t, path, "radius_error", o.radius_error, kNonNegative);
  try {
    o.validate(path);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(r.source() + ": " + e.what());
  }
  return o;
}

void read_obstacles(const Reader& r, const toml::table& root, std::vector<Obstacle>& obstacles) {
  const toml::node* n = root.get("obstacles");
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a)
    r.fail_value("obstacles", *n,
                 "an array of tables [[obstacles]]: discs (x, y, radius), boxes, segments or polygons (shape = ...)");
  obstacles.assign(a->size(), Obstacle{});
  for (size_t i = 0; i < a->size(); ++i) {
    const std::string path = item("obstacles", i);
    if (!(*a)[i].is_table()) r.fail_value(path, (*a)[i], "a table { x = M, y = M, radius = M }");
    obstacles[i] = read_obstacle(r, *(*a)[i].as_table(), path);
  }
}

// The numeric keys a campaign may vary, without their indices ("obstacles[2].x" → "obstacles.x").
const std::vector<std::string_view>& numeric_keys() {
  static const std::vector<std::string_view> keys = {"vehicle.l1",
                                                     "vehicle.l2",
                                                     "vehicle.tractor.ahead",
                                                     "vehicle.tractor.behind",
                                                     "vehicle.tractor.width",
                                                     "vehicle.trailer.ahead",
                                                     "vehicle.trailer.behind",
                                                     "vehicle.trailer.width",
                                                     "limits.v_max",
                                                     "limits.a_max",
                                                     "limits.psi_max",
                                                     "limits.delta1_max",
                                                     "limits.delta2_max",
                                                     "limits.jerk_max",
                                                     "limits.omega1_max",
                                                     "limits.omega2_max",
                                                     "initial.lateral_offset",
                                                     "initial.heading_offset",
                                                     "initial.longitudinal_offset",
                                                     "initial.speed",
                                                     "initial.psi",
                                                     "reference.start",
                                                     "reference.speed",
                                                     "reference.initial_speed",
                                                     "reference.transition_length",
                                                     "reference.segments.line",
                                                     "reference.segments.arc_radius",
                                                     "reference.segments.turn_deg",
                                                     "progress.blocked_after",
                                                     "progress.min_progress",
                                                     "progress.finish_distance",
                                                     "progress.speed_margin",
                                                     "progress.max_path_distance",
                                                     "progress.max_heading_error",
                                                     "detour.offsets",
                                                     "detour.trigger_depth",
                                                     "detour.max_curvature",
                                                     "detour.lookahead",
                                                     "detour.check_period",
                                                     "detour.margin",
                                                     "detour.rejoin",
                                                     "mpc.ts",
                                                     "mpc.msttr.q",
                                                     "mpc.msttr.p",
                                                     "mpc.msttr.r",
                                                     "mpc.ssttr.q",
                                                     "mpc.ssttr.p",
                                                     "mpc.ssttr.r",
                                                     "safety.period",
                                                     "safety.state_limit_gains",
                                                     "safety.slack_weight",
                                                     "safety.ecbf_gains",
                                                     "safety.points.offset",
                                                     "safety.points.clearance",
                                                     "safety.speed_weight",
                                                     "safety.covering.tolerance",
                                                     "safety.covering.margin",
                                                     "safety.gains.msttr.tractor",
                                                     "safety.gains.msttr.trailer",
                                                     "safety.gains.ssttr.tractor",
                                                     "safety.gains.ssttr.trailer",
                                                     "safety.gains.msttr.tractor.1",
                                                     "safety.gains.msttr.tractor.2",
                                                     "safety.gains.msttr.tractor.3",
                                                     "safety.gains.msttr.trailer.1",
                                                     "safety.gains.msttr.trailer.2",
                                                     "safety.gains.msttr.trailer.3",
                                                     "safety.gains.ssttr.tractor.1",
                                                     "safety.gains.ssttr.tractor.2",
                                                     "safety.gains.ssttr.tractor.3",
                                                     "safety.gains.ssttr.trailer.1",
                                                     "safety.gains.ssttr.trailer.2",
                                                     "safety.gains.ssttr.trailer.3",
                                                     "safety.uncertainty.footprint",
                                                     "safety.backup.horizon",
                                                     "safety.backup.stop_speed",
                                                     "safety.backup.substep",
                                                     "simulation.duration",
                                                     "simulation.substep",
                                                     "plant.l1",
                                                     "plant.l2",
                                                     "plant.tractor.ahead",
                                                     "plant.tractor.behind",
                                                     "plant.tractor.width",
                                                     "plant.trailer.ahead",
                                                     "plant.trailer.behind",
                                                     "plant.trailer.width",
                                                     "sensing.state_noise.x1",
                                                     "sensing.state_noise.y1",
                                                     "sensing.state_noise.v",
                                                     "sensing.state_noise.a",
                                                     "sensing.state_noise.theta",
                                                     "sensing.state_noise.psi",
                                                     "sensing.state_noise.delta1",
                                                     "sensing.state_noise.delta2",
                                                     "sensing.obstacle_position_noise",
                                                     "sensing.obstacle_radius_noise",
                                                     "sensing.clip",
                                                     "sensing.delay",
                                                     "sensing.drop_probability",
                                                     "actuation.delay",
                                                     "actuation.lag",
                                                     "safety.uncertainty.l1",
                                                     "safety.uncertainty.l2",
                                                     "safety.uncertainty.state.x1",
                                                     "safety.uncertainty.state.y1",
                                                     "safety.uncertainty.state.v",
                                                     "safety.uncertainty.state.a",
                                                     "safety.uncertainty.state.theta",
                                                     "safety.uncertainty.state.psi",
                                                     "safety.uncertainty.state.delta1",
                                                     "safety.uncertainty.state.delta2",
                                                     "safety.uncertainty.obstacle_position",
                                                     "safety.uncertainty.obstacle_radius",
                                                     "safety.uncertainty.delay",
                                                     "safety.uncertainty.measurement_delay",
                                                     "obstacles.x",
                                                     "obstacles.y",
                                                     "obstacles.radius",
                                                     "obstacles.vx",
                                                     "obstacles.vy",
                                                     "obstacles.heading",
                                                     "obstacles.length",
                                                     "obstacles.width",
                                                     "obstacles.yaw_rate",
                                                     "obstacles.x0",
                                                     "obstacles.y0",
                                                     "obstacles.x1",
                                                     "obstacles.y1",
                                                     "obstacles.thickness",
                                                     "obstacles.position_error",
                                                     "obstacles.radius_error"};
  return keys;
}

/// "obstacles[2].x" → "obstacles.x"; false when the brackets are not [digits].
bool strip_indices(std::string_view key, std::string& out) {
  out.clear();
  for (size_t i = 0; i < key.size(); ++i) {
    if (key[i] != '[') {
      out += key[i];
      continue;
    }
    const size_t close = key.find(']', i);
    if (close == std::string_view::npos || close == i + 1) return false;
    for (size_t j = i + 1; j < close; ++j)
      if (key[j] < '0' || key[j] > '9') return false;
    i = close;
  }
  return true;
}

void read_campaign_table(const Reader& r, const toml::table& t, const std::string& prefix,
                         std::vector<CampaignRange>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (v.is_table()) {  // campaign.obstacles.radius written without quotes is a nested table
      read_campaign_table(r, *v.as_table(), key, out);
      continue;
    }
    const std::string where = "campaign.\"" + key + "\"";
    std::string plain;
    const auto& known = numeric_keys();
    if (!strip_indices(key, plain) || std::find(known.begin(), known.end(), plain) == known.end()) {
      const std::string guess = closest(plain.empty() ? key : plain, known);
      r.fail(where, "not a numeric key of the scenario format" +
                        (guess.empty() ? std::string() : " (did you mean \"" + guess + "\"?)") +
                        "; a campaign varies keys such as \"obstacles.radius\", \"obstacles[0].x\", "
                        "\"initial.lateral_offset\"");
    }
    const toml::array* a = v.as_array();
    if (!a || a->size() != 2) r.fail_value(where, v, "[low, high]");
    CampaignRange c;
    c.key = key;
    c.low = r.to_number((*a)[0], where + "[0]", kFinite);
    c.high = r.to_number((*a)[1], where + "[1]", kFinite);
    if (!(c.low <= c.high)) r.fail_value(where, v, "[low, high] with low <= high");
    out.push_back(c);
  }
}

/// An obstacle's shape as the keys of its [[obstacles]] table.
toml::table obstacle_shape_table(const Obstacle& o) {
  switch (o.kind) {
    case ShapeKind::kBox:
      return toml::table{{"shape", "box"},
                         {"x", o.x},
                         {"y", o.y},
                         {"heading", o.heading},
                         {"length", 2.0 * o.vertices[0].x},
                         {"width", 2.0 * o.vertices[0].y},
                         {"radius", o.radius},
                         {"vx", o.vx},
                         {"vy", o.vy},
                         {"yaw_rate", o.yaw_rate}};
    case ShapeKind::kSegment: {
      const Point2<double> a = o.vertex(0), b = o.vertex(1);
      return toml::table{{"shape", "segment"},          {"x0", a.x},  {"y0", a.y}, {"x1", b.x}, {"y1", b.y},
                         {"thickness", 2.0 * o.radius}, {"vx", o.vx}, {"vy", o.vy}};
    }
    case ShapeKind::kPolygon: {
      toml::array vertices;
      for (int i = 0; i < o.num_vertices; ++i) {
        const Point2<double> v = o.vertex(i);
        vertices.push_back(toml::array{v.x, v.y});
      }
      return toml::table{{"shape", "polygon"}, {"vertices", std::move(vertices)}, {"radius", o.radius}, {"vx", o.vx},
                         {"vy", o.vy},         {"yaw_rate", o.yaw_rate}};
    }
    case ShapeKind::kDisc: break;
  }
  return toml::table{{"x", o.x}, {"y", o.y}, {"radius", o.radius}, {"vx", o.vx}, {"vy", o.vy}};
}

/// An obstacle as its [[obstacles]] table (what read_obstacle reads back to the same obstacle).
toml::table obstacle_table(const Obstacle& o) {
  toml::table t = obstacle_shape_table(o);
  if (o.position_error >= 0.0) t.insert("position_error", o.position_error);
  if (o.radius_error >= 0.0) t.insert("radius_error", o.radius_error);
  return t;
}

/// Checks that involve more than one key; run after every key is read.
void cross_check(const Reader& r, const Scenario& s) {
  const MsttrLimits& l = s.vehicle.limits;
  const std::string v_max = "limits.v_max = " + format_double(l.v_max);
  if (s.reference.speed > l.v_max)
    r.fail_value("reference.speed", format_double(s.reference.speed), "a speed <= " + v_max);
  if (s.reference.initial_speed > l.v_max)
    r.fail_value("reference.initial_speed", format_double(s.reference.initial_speed), "a speed <= " + v_max);
  if (s.initial.speed && *s.initial.speed > l.v_max)
    r.fail_value("initial.speed", format_double(*s.initial.speed), "a speed <= " + v_max);
  if (s.initial.psi && !(std::abs(*s.initial.psi) <= l.psi_max))
    r.fail_value("initial.psi", format_double(*s.initial.psi),
                 "|psi| <= limits.psi_max = " + format_double(l.psi_max) + " (the articulation limit)");

  // A tighter arc than the tractor can drive is a path no controller can follow.
  const double min_radius = s.vehicle.l1 / std::tan(l.delta1_max);
  for (size_t i = 0; i < s.reference.segments.size(); ++i) {
    const PathSegmentSpec& seg = s.reference.segments[i];
    if (seg.is_arc() && seg.arc_radius < min_radius)
      r.fail_value(item("reference.segments", i) + ".arc_radius", format_double(seg.arc_radius),
                   "a radius >= " + format_double(min_radius) +
                       " m, the tractor's minimum turning radius vehicle.l1 / tan(limits.delta1_max)");
  }

  const double ts = s.mpc.ts, dt = s.simulation.substep;
  // The simulator records every sub-step (and counts them in an int): bounded memory and work.
  constexpr double kMaxSubsteps = 1e6;
  if (!(s.simulation.duration / dt <= kMaxSubsteps))
    r.fail_value("simulation.duration", format_double(s.simulation.duration),
                 "at most " + bound_text(kMaxSubsteps) + " sub-steps of simulation.substep = " + format_double(dt) +
                     " s (the simulator records every sub-step)");
  if (!whole_ratio(ts, dt))
    r.fail_value(
        "simulation.substep", format_double(dt),
        "a divisor of mpc.ts = " + format_double(ts) + " (the plant steps a whole number of times per period)");
  if (s.safety.period > 0.0) {
    const double p = s.safety.period;
    if (!whole_ratio(ts, p))
      r.fail_value("safety.period", format_double(p),
                   "0 (= mpc.ts) or a divisor of mpc.ts = " + format_double(ts) +
                       " (the filter runs a whole number of "
                       "times per MPC period)");
    if (p < dt * (1 - 1e-9) || !whole_ratio(p, dt))
      r.fail_value("safety.period", format_double(p),
                   "a whole multiple of simulation.substep = " + format_double(dt) +
                       " (the input changes only between sub-steps)");
  }
  // Delays are whole numbers of sub-steps: the simulated world keeps its history on that grid.
  const auto on_grid = [&](const char* key, double delay) {
    if (delay > 0.0 && !whole_ratio(delay, dt))
      r.fail_value(key, format_double(delay),
                   "0 or a whole multiple of simulation.substep = " + format_double(dt) +
                       " (the simulated world keeps its history on the sub-step grid)");
  };
  on_grid("sensing.delay", s.sensing.delay);
  on_grid("actuation.delay", s.actuation.delay);
  if (s.safety.scheme == SafetyScheme::kEcbf && s.model != ModelKind::kSsttr)
    r.fail_value("safety.scheme", "\"ecbf\"",
                 "\"multi-cbf\" or \"none\" with model = \"" + std::string(to_string(s.model)) +
                     "\": the ECBF baseline is the paper's SSTTR scheme (tractor barrier of relative degree 2); "
                     "set model = \"ssttr\" to use it");
}

Scenario parse_table(const toml::table& root, const std::string& source) {
  const Reader r(source);
  r.known_keys(root, "",
               {"name", "description", "model", "vehicle", "limits", "initial", "reference", "progress", "detour",
                "mpc", "safety", "simulation", "plant", "sensing", "actuation", "obstacles", "campaign"},
               "a scenario (top level)");
  Scenario s;
  s.source = source;
  if (!r.string(root, "", "name", s.name)) r.fail("name", "missing; every scenario needs name = \"...\"");
  if (s.name.empty()) r.fail_value("name", "\"\"", "a non-empty string");
  r.string(root, "", "description", s.description);
  r.choice(root, "", "model", s.model, {ModelKind::kMsttr, ModelKind::kSsttr});
  read_vehicle(r, root, s.vehicle);
  read_initial(r, root, s.initial);
  read_reference(r, root, s.reference);
  read_progress(r, root, s.progress);
  read_detour(r, root, s.detour);
  read_mpc(r, root, s.mpc);
  read_safety(r, root, s.safety);
  read_simulation(r, root, s.simulation);
  read_plant(r, root, s.vehicle, s.plant);
  read_sensing(r, root, s.sensing);
  read_actuation(r, root, s.actuation);
  read_obstacles(r, root, s.obstacles);
  if (const toml::table* c = r.table(root, "", "campaign")) read_campaign_table(r, *c, "", s.campaign);
  // The covering must hold every box of the vehicle before anything is built from it.
  resolve_covering(s);
  cross_check(r, s);
  detail::check_buildable(s);
  return s;
}

// ---- writing ----

toml::array numbers_array(const double* v, size_t n) {
  toml::array a;
  for (size_t i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}
toml::array numbers_array(const std::vector<double>& v) { return numbers_array(v.data(), v.size()); }

toml::table footprint_table(const Footprint& f) {
  return toml::table{{"ahead", f.ahead}, {"behind", f.behind}, {"width", f.width}};
}

toml::table weights_table(const MpcWeights& w) {
  return toml::table{{"q", numbers_array(w.q)}, {"p", numbers_array(w.p)}, {"r", numbers_array(w.r)}};
}

toml::table degree_gains_table(const DegreeGains& g) {
  toml::table t;
  for (size_t r = 1; r <= g.by_degree.size(); ++r)
    if (g.of(static_cast<int>(r))) t.insert(std::to_string(r), numbers_array(*g.of(static_cast<int>(r))));
  return t;
}
toml::table gains_table(const BodyGains& g) {
  return toml::table{{"tractor", degree_gains_table(g.tractor)}, {"trailer", degree_gains_table(g.trailer)}};
}

/// A body's disc count as written: the number, or "auto".
void insert_count(toml::table& t, const char* body, int n) {
  if (n > 0) t.insert(body, static_cast<int64_t>(n));
  else t.insert(body, "auto");
}
toml::table covering_table(const CoveringSpec& c) {
  toml::table discs;
  insert_count(discs, "tractor", c.tractor_discs);
  insert_count(discs, "trailer", c.trailer_discs);
  return toml::table{{"discs", std::move(discs)}, {"tolerance", c.tolerance}, {"margin", c.margin}};
}

toml::table per_state_table(const PerState& p) {
  toml::table t;
  for (const auto& [name, v] : p.values) t.insert(name, v);
  return t;
}

toml::table uncertainty_table(const UncertaintySpec& u) {
  toml::table t{{"state", per_state_table(u.state)},
                {"obstacle_position", u.obstacle_position},
                {"obstacle_radius", u.obstacle_radius},
                {"delay", u.delay},
                {"measurement_delay", u.measurement_delay},
                {"footprint", u.footprint},
                {"monitor", u.monitor}};
  if (u.l1) t.insert("l1", numbers_array(u.l1->data(), 2));
  if (u.l2) t.insert("l2", numbers_array(u.l2->data(), 2));
  return t;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source) {
  return parse_table(toml_text::parse(text, source), source);
}

Scenario detail::load_scenario(const std::string& name_or_path, const std::string& installed) {
  const std::string path = detail::find_scenario(name_or_path, {}, installed);
  return parse_scenario(toml_text::read_file(path), path);
}

std::string to_toml(const Scenario& s) {
  toml::table root;
  root.insert("name", s.name);
  root.insert("description", s.description);
  root.insert("model", to_string(s.model));

  const MsttrParams& v = s.vehicle;
  root.insert("vehicle", toml::table{{"l1", v.l1},
                                     {"l2", v.l2},
                                     {"tractor", footprint_table(v.tractor)},
                                     {"trailer", footprint_table(v.trailer)}});
  const MsttrLimits& l = v.limits;
  root.insert("limits", toml::table{{"v_max", l.v_max},
                                    {"a_max", l.a_max},
                                    {"psi_max", l.psi_max},
                                    {"delta1_max", l.delta1_max},
                                    {"delta2_max", l.delta2_max},
                                    {"jerk_max", l.jerk_max},
                                    {"omega1_max", l.omega1_max},
                                    {"omega2_max", l.omega2_max}});

  toml::table initial{{"lateral_offset", s.initial.lateral_offset},
                      {"heading_offset", s.initial.heading_offset},
                      {"longitudinal_offset", s.initial.longitudinal_offset}};
  if (s.initial.speed) initial.insert("speed", *s.initial.speed);
  if (s.initial.psi) initial.insert("psi", *s.initial.psi);
  root.insert("initial", std::move(initial));

  toml::array segments;
  for (const PathSegmentSpec& seg : s.reference.segments) {
    if (seg.is_arc()) segments.push_back(toml::table{{"arc_radius", seg.arc_radius}, {"turn_deg", seg.turn_deg}});
    else segments.push_back(toml::table{{"line", seg.line}});
  }
  root.insert("reference", toml::table{{"start", numbers_array(s.reference.start.data(), 3)},
                                       {"speed", s.reference.speed},
                                       {"initial_speed", s.reference.initial_speed},
                                       {"transition_length", s.reference.transition_length},
                                       {"stop_at_end", s.reference.stop_at_end},
                                       {"mode", to_string(s.reference.mode)},
                                       {"segments", std::move(segments)}});
  root.insert("progress", toml::table{{"blocked_after", s.progress.blocked_after},
                                      {"min_progress", s.progress.min_progress},
                                      {"finish_distance", s.progress.finish_distance},
                                      {"speed_margin", s.progress.speed_margin},
                                      {"max_path_distance", s.progress.max_path_distance},
                                      {"max_heading_error", s.progress.max_heading_error}});
  root.insert("detour", toml::table{{"enabled", s.detour.enabled},
                                    {"offsets", numbers_array(s.detour.offsets)},
                                    {"trigger_depth", s.detour.trigger_depth},
                                    {"level_sets", s.detour.level_sets},
                                    {"candidates_per_step", static_cast<int64_t>(s.detour.candidates_per_step)},
                                    {"max_curvature", s.detour.max_curvature},
                                    {"lookahead", s.detour.lookahead},
                                    {"check_period", s.detour.check_period},
                                    {"margin", s.detour.margin},
                                    {"rejoin", s.detour.rejoin},
                                    {"deferred", s.detour.deferred}});

  root.insert("mpc", toml::table{{"horizon", static_cast<int64_t>(s.mpc.horizon)},
                                 {"ts", s.mpc.ts},
                                 {"qp_max_iterations", static_cast<int64_t>(s.mpc.qp_max_iterations)},
                                 {"msttr", weights_table(s.mpc.msttr)},
                                 {"ssttr", weights_table(s.mpc.ssttr)}});

  const SafetySpec& sf = s.safety;
  toml::table safety{
      {"scheme", to_string(sf.scheme)},
      {"period", sf.period},
      {"gain_form", to_string(sf.gain_form)},
      {"state_limits", sf.state_limits},
      {"state_limit_gains", numbers_array(sf.state_limit_gains)},
      {"slack_weight", sf.slack_weight},
      {"qp_max_iterations", static_cast<int64_t>(sf.qp_max_iterations)},
      {"ecbf_gains", numbers_array(sf.ecbf_gains)},
      {"speed_weight", sf.speed_weight},
      {"gains", toml::table{{"msttr", gains_table(sf.msttr_gains)}, {"ssttr", gains_table(sf.ssttr_gains)}}},
      {"uncertainty", uncertainty_table(sf.uncertainty)},
      {"backup", toml::table{{"enabled", sf.backup.enabled},
                             {"horizon", sf.backup.horizon},
                             {"stop_speed", sf.backup.stop_speed},
                             {"substep", sf.backup.substep}}}};
  // The covering as written, so that reading the text back resolves the same points.
  if (sf.covering.kind == CoveringKind::kFootprint) {
    safety.insert("covering", covering_table(sf.covering));
  } else if (sf.covering.kind == CoveringKind::kPaper) {
    safety.insert("covering", "paper");
  } else {
    toml::array points;
    for (const BarrierPointSpec& p : sf.points)
      points.push_back(toml::table{{"body", body_name(p.body)}, {"offset", p.offset}, {"clearance", p.clearance}});
    safety.insert("points", std::move(points));
  }
  root.insert("safety", std::move(safety));

  root.insert(
      "simulation",
      toml::table{{"duration", s.simulation.duration}, {"substep", s.simulation.substep}, {"seed", s.simulation.seed}});
  if (s.plant.any()) {
    toml::table plant;
    if (s.plant.l1) plant.insert("l1", *s.plant.l1);
    if (s.plant.l2) plant.insert("l2", *s.plant.l2);
    if (s.plant.tractor) plant.insert("tractor", footprint_table(*s.plant.tractor));
    if (s.plant.trailer) plant.insert("trailer", footprint_table(*s.plant.trailer));
    root.insert("plant", std::move(plant));
  }
  const SensingSpec& se = s.sensing;
  root.insert("sensing", toml::table{{"state_noise", per_state_table(se.state_noise)},
                                     {"obstacle_position_noise", se.obstacle_position_noise},
                                     {"obstacle_radius_noise", se.obstacle_radius_noise},
                                     {"clip", se.clip},
                                     {"delay", se.delay},
                                     {"drop_probability", se.drop_probability}});
  root.insert("actuation", toml::table{{"delay", s.actuation.delay}, {"lag", s.actuation.lag}});

  toml::array obstacles;
  for (const Obstacle& o : s.obstacles) obstacles.push_back(obstacle_table(o));
  root.insert("obstacles", std::move(obstacles));

  if (!s.campaign.empty()) {
    toml::table campaign;
    for (const CampaignRange& c : s.campaign) campaign.insert(c.key, toml::array{c.low, c.high});
    root.insert("campaign", std::move(campaign));
  }
  return toml_text::emit(root);
}

}  // namespace mcbf
