// libFuzzer harness of the scenario parser (cpp/src/scenario.cpp, cpp/src/toml_text.cpp).
// The input is scenario text. The contract checked, in three layers:
//  1. TOML: toml_text::parse returns a table or throws ScenarioError whose message starts with the
//     source; a parsed table written out by toml_text::emit reads back to an equal table (the writer
//     is ours, the reader is toml++: this is what keeps `mcbf.scenario` overrides lossless).
//  2. Scenario: parse_scenario returns a Scenario or throws ScenarioError naming the source; an
//     accepted scenario round-trips exactly: to_toml(parse(to_toml(s))) == to_toml(s).
//  3. Controller (built as fuzz_scenario_controller, with MCBF_FUZZ_CONTROLLER): a Controller built
//     from an accepted scenario (its own model and scheme) either throws std::invalid_argument with a
//     message, or its first steps from the scenario's initial state return a finite command with a
//     defined status. Compiling the controller with the sanitizers takes minutes on 2 cores, so the
//     CI's bounded run builds the parser harness only and checks the controller through Python
//     (tests/fuzz/fuzz_scenario.py); `tools/fuzz --long` runs this one too.
// Anything else (another exception, a sanitizer report, a hang under -timeout, -rss_limit_mb) is a bug.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "mcbf/scenario/scenario.hpp"
#include "toml_text.hpp"
#ifdef MCBF_FUZZ_CONTROLLER
#include "mcbf/controller.hpp"
#include "mcbf/scenario/config.hpp"
#endif

namespace {

using namespace mcbf;

const std::string kSource = "fuzz.toml";

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scenario: %s\n%s\n", what, detail.c_str());
  std::abort();
}

void expect_names_source(const std::exception& e, const char* where) {
  const std::string m = e.what();
  if (m.rfind(kSource, 0) != 0) bug(where, "message does not start with the source: " + m);
}

/// Table equality that takes NaN == NaN (toml++'s operator== follows IEEE: nan != nan) and a
/// value's type into account (3 and 3.0 are different TOML values).
bool same(const toml::node& a, const toml::node& b) {
  if (a.type() != b.type()) return false;
  if (const auto* fa = a.as_floating_point()) {
    const double x = fa->get(), y = b.as_floating_point()->get();
    return (std::isnan(x) && std::isnan(y)) || (x == y && std::signbit(x) == std::signbit(y));
  }
  if (const auto* ta = a.as_table()) {
    const toml::table& tb = *b.as_table();
    if (ta->size() != tb.size()) return false;
    for (const auto& [k, v] : *ta) {
      const toml::node* w = tb.get(k.str());
      if (!w || !same(v, *w)) return false;
    }
    return true;
  }
  if (const auto* aa = a.as_array()) {
    const toml::array& ab = *b.as_array();
    if (aa->size() != ab.size()) return false;
    for (size_t i = 0; i < aa->size(); ++i)
      if (!same((*aa)[i], ab[i])) return false;
    return true;
  }
  if (const auto* v = a.as_string()) return *v == *b.as_string();
  if (const auto* v = a.as_integer()) return *v == *b.as_integer();
  if (const auto* v = a.as_boolean()) return *v == *b.as_boolean();
  if (const auto* v = a.as_date()) return *v == *b.as_date();
  if (const auto* v = a.as_time()) return *v == *b.as_time();
  if (const auto* v = a.as_date_time()) return *v == *b.as_date_time();
  return false;
}

#ifdef MCBF_FUZZ_CONTROLLER
template <class Model>
void run_controller(const Scenario& s) {
  using Ctrl = Controller<Model, 8>;
  std::unique_ptr<Ctrl> c;
  try {
    c = std::make_unique<Ctrl>(s);
  } catch (const std::invalid_argument& e) {
    // A configuration the controller refuses must say why; not every component's message names the
    // file (the safety filter's start "safety_filter.points[0] ..."), so only a message is required.
    if (std::string(e.what()).empty()) bug("Controller threw std::invalid_argument without a message", to_toml(s));
    return;
  }
  const typename Model::State x0 = initial_state(s, c->model(), c->reference());
  const int n = std::min<int>(static_cast<int>(s.obstacles.size()), 8);
  const ObstacleView obstacles{s.obstacles.data(), n};
  typename Model::State x = x0;
  for (int k = 0; k < 3; ++k) {
    const Command<Model>& cmd = c->step(k * c->period(), x, obstacles);
    if (!cmd.u_safe.allFinite()) bug("controller step returned a non-finite command", to_toml(s));
    const int status = static_cast<int>(cmd.status);
    if (status < 0 || status >= kNumControllerStatuses) bug("controller step returned an undefined status", to_toml(s));
    // The next state: a small plausible move along the reference (the step must cope with any
    // finite state; moving keeps the MPC's warm start path exercised).
    x = c->reference().state((k + 1) * c->period());
    x[Model::kX1] += x0[Model::kX1] - c->reference().state(0.0)[Model::kX1];
    x[Model::kY1] += x0[Model::kY1] - c->reference().state(0.0)[Model::kY1];
  }
}
#endif

void check(const std::string& text) {
  // 1. TOML reader and writer.
  toml::table doc;
  try {
    doc = toml_text::parse(text, kSource);
  } catch (const ScenarioError& e) {
    expect_names_source(e, "toml_text::parse error without the source");
    return;
  }
  const std::string written = toml_text::emit(doc);
  try {
    const toml::table again = toml_text::parse(written, kSource);
    if (!same(doc, again)) bug("toml_text::emit does not read back to the same table", written);
  } catch (const ScenarioError& e) {
    bug("toml_text::emit wrote text that does not parse", std::string(e.what()) + "\n---\n" + written);
  }

  // 2. Scenario.
  Scenario s;
  try {
    s = parse_scenario(text, kSource);
  } catch (const ScenarioError& e) {
    expect_names_source(e, "parse_scenario error without the source");
    return;
  }
  const std::string t1 = to_toml(s);
  std::string t2;
  try {
    t2 = to_toml(parse_scenario(t1, kSource));
  } catch (const ScenarioError& e) {
    bug("to_toml(parse_scenario(text)) is refused by parse_scenario", std::string(e.what()) + "\n---\n" + t1);
  }
  if (t1 != t2) bug("to_toml(parse(to_toml(s))) != to_toml(s)", t1 + "\n---\n" + t2);

#ifdef MCBF_FUZZ_CONTROLLER
  // 3. Controller.
  if (s.model == ModelKind::kMsttr) run_controller<Msttr>(s);
  else run_controller<Ssttr>(s);
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check(text);
  } catch (const std::exception& e) {
    bug("unexpected exception", std::string(typeid(e).name()) + ": " + e.what());
  } catch (...) {
    bug("unexpected exception", "not a std::exception");
  }
  return 0;
}
