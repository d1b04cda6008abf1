// Scenarios in Python: the C++ parser (one parser for every consumer), its result as read-only nested
// objects with the C++ names, and TOML text <-> dict through the same toml++ reader and writer, so
// that mcbf.scenario can apply overrides to a document and still get the C++ validation.

#include <pybind11/stl.h>

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>

#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/scenario/covering.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/scenario/search.hpp"
#include "registry.hpp"
#include "toml_text.hpp"

namespace py = pybind11;

namespace {

using namespace mcbf;

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

py::object to_python(const toml::node& node, const std::string& key, const std::string& source) {
  switch (node.type()) {
    case toml::node_type::string: return py::str(node.as_string()->get());
    case toml::node_type::integer: return py::int_(node.as_integer()->get());
    case toml::node_type::floating_point: return py::float_(node.as_floating_point()->get());
    case toml::node_type::boolean: return py::bool_(node.as_boolean()->get());
    case toml::node_type::array: {
      py::list out;
      const toml::array& a = *node.as_array();
      for (size_t i = 0; i < a.size(); ++i) out.append(to_python(a[i], key + "[" + std::to_string(i) + "]", source));
      return std::move(out);
    }
    case toml::node_type::table: {
      py::dict out;
      for (const auto& [k, v] : *node.as_table())
        out[py::str(std::string(k.str()))] = to_python(v, child(key, k.str()), source);
      return std::move(out);
    }
    default:
      throw ScenarioError(source + ": " + key + " = " + toml_text::show(node) +
                          ": dates and times are not used in scenario files");
  }
}

toml::table to_table(const py::dict& d, const std::string& path);

toml::array to_array(const py::handle& seq, const std::string& path);

void insert_value(const py::handle& v, const std::string& key, const std::function<void(toml::node&&)>& put) {
  // bool before int: Python's True is an int.
  if (py::isinstance<py::bool_>(v)) {
    toml::value<bool> b(v.cast<bool>());
    put(std::move(b));
  } else if (py::isinstance<py::int_>(v)) {
    long long i;
    try {
      i = v.cast<long long>();
    } catch (const py::cast_error&) {
      throw py::value_error(key + ": the integer " + py::str(v).cast<std::string>() + " does not fit in 64 bits");
    }
    toml::value<int64_t> n(static_cast<int64_t>(i));
    put(std::move(n));
  } else if (py::isinstance<py::float_>(v)) {
    toml::value<double> f(v.cast<double>());
    put(std::move(f));
  } else if (py::isinstance<py::str>(v)) {
    toml::value<std::string> s(v.cast<std::string>());
    put(std::move(s));
  } else if (py::isinstance<py::dict>(v)) {
    put(to_table(v.cast<py::dict>(), key));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    put(to_array(v, key));
  } else {
    throw py::type_error(key + ": cannot write a value of type " +
                         py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>() +
                         " to TOML (expected bool, int, float, str, list or dict)");
  }
}

toml::array to_array(const py::handle& seq, const std::string& path) {
  toml::array out;
  size_t i = 0;
  for (const py::handle& e : seq) {
    insert_value(e, path + "[" + std::to_string(i++) + "]", [&](toml::node&& n) { out.push_back(std::move(n)); });
  }
  return out;
}

toml::table to_table(const py::dict& d, const std::string& path) {
  toml::table out;
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw py::type_error(path + ": TOML keys are strings, got " + py::repr(k).cast<std::string>());
    const std::string key = k.cast<std::string>();
    insert_value(v, child(path, key), [&](toml::node&& n) { out.insert(key, std::move(n)); });
  }
  return out;
}

template <class E>
void enum_str(py::enum_<E>& e) {
  e.def(
      "__str__", [](E v) { return std::string(to_string(v)); }, "The name used in scenario files.");
}

}  // namespace

MCBF_BINDING(15, scenario) {
  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  m.attr("ScenarioError").attr("__doc__") =
      "A scenario file that cannot be used; the message names the file, the key and the problem.";

  py::enum_<ModelKind> model(m, "ModelKind", "The vehicle model of a scenario (str() gives its name in files).");
  model.value("MSTTR", ModelKind::kMsttr).value("SSTTR", ModelKind::kSsttr);
  enum_str(model);
  py::enum_<SafetyScheme> scheme(m, "SafetyScheme", "The safety layer of a scenario (str(): \"multi-cbf\", ...).");
  scheme.value("MULTI_CBF", SafetyScheme::kMultiCbf)
      .value("ECBF", SafetyScheme::kEcbf)
      .value("NONE", SafetyScheme::kNone);
  enum_str(scheme);
  py::enum_<GainForm> form(m, "GainForm",
                           "How barrier gains are read: nested class-K gains or polynomial coefficients.");
  form.value("NESTED", GainForm::kNested).value("COEFFICIENTS", GainForm::kCoefficients);
  enum_str(form);

  py::class_<PathSegmentSpec>(m, "PathSegmentSpec", "A straight line (line > 0) or an arc (arc_radius > 0, turn_deg).")
      .def_readonly("line", &PathSegmentSpec::line, "length of a straight segment [m]")
      .def_readonly("arc_radius", &PathSegmentSpec::arc_radius, "radius of an arc [m] (0 for a line)")
      .def_readonly("turn_deg", &PathSegmentSpec::turn_deg, "signed turn of an arc [deg], positive = left")
      .def_property_readonly("is_arc", &PathSegmentSpec::is_arc)
      .def("__repr__", [](const PathSegmentSpec& s) {
        return s.is_arc() ? "{ arc_radius = " + toml_text::format_double(s.arc_radius) +
                                ", turn_deg = " + toml_text::format_double(s.turn_deg) + " }"
                          : "{ line = " + toml_text::format_double(s.line) + " }";
      });

  py::class_<ReferenceSpec>(m, "ReferenceSpec", "The reference path and speed ([reference]).")
      .def_readonly("start", &ReferenceSpec::start, "[x m, y m, heading rad]")
      .def_readonly("speed", &ReferenceSpec::speed, "cruise speed [m/s]")
      .def_readonly("initial_speed", &ReferenceSpec::initial_speed, "speed at t = 0 [m/s]")
      .def_readonly("transition_length", &ReferenceSpec::transition_length, "clothoid length [m]; 0 = automatic")
      .def_readonly("stop_at_end", &ReferenceSpec::stop_at_end)
      .def_readonly("segments", &ReferenceSpec::segments);

  py::class_<InitialSpec>(m, "InitialSpec", "The initial state relative to the reference's start ([initial]).")
      .def_readonly("lateral_offset", &InitialSpec::lateral_offset, "[m], positive = left")
      .def_readonly("heading_offset", &InitialSpec::heading_offset, "[rad]")
      .def_readonly("longitudinal_offset", &InitialSpec::longitudinal_offset, "[m] along the start heading")
      .def_readonly("speed", &InitialSpec::speed, "[m/s] or None (= reference.initial_speed)")
      .def_readonly("psi", &InitialSpec::psi, "[rad] or None (= 0)");

  py::class_<MpcWeights>(m, "MpcWeights", "Diagonals of the MPC's Q, P, R for one model.")
      .def_readonly("q", &MpcWeights::q)
      .def_readonly("p", &MpcWeights::p)
      .def_readonly("r", &MpcWeights::r);

  py::class_<MpcSpec>(m, "MpcSpec", "The LTV-MPC's settings ([mpc]).")
      .def_readonly("horizon", &MpcSpec::horizon)
      .def_readonly("ts", &MpcSpec::ts, "sampling time [s]")
      .def_readonly("qp_max_iterations", &MpcSpec::qp_max_iterations)
      .def_readonly("msttr", &MpcSpec::msttr)
      .def_readonly("ssttr", &MpcSpec::ssttr)
      .def("weights", &MpcSpec::weights, py::arg("model"), py::return_value_policy::reference_internal);

  py::class_<BarrierPointSpec>(m, "BarrierPointSpec", "A point on a body with one barrier per obstacle.")
      .def_readonly("body", &BarrierPointSpec::body)
      .def_readonly("offset", &BarrierPointSpec::offset, "ahead of the body's reference point [m]")
      .def_readonly("clearance", &BarrierPointSpec::clearance, "rho [m]: h = |p - o|^2 - (rho + r)^2");

  // A body's gains as {relative degree: gains}, the degrees that have gains.
  auto by_degree = [](const DegreeGains& g) {
    std::map<int, std::vector<double>> out;
    for (int r = 1; r <= static_cast<int>(g.by_degree.size()); ++r)
      if (g.of(r)) out[r] = *g.of(r);
    return out;
  };
  py::class_<BodyGains>(m, "BodyGains",
                        "Barrier gains of one model: per body, {relative degree: gains} (r gains for degree r).")
      .def_property_readonly("tractor", [by_degree](const BodyGains& g) { return by_degree(g.tractor); })
      .def_property_readonly("trailer", [by_degree](const BodyGains& g) { return by_degree(g.trailer); });

  py::enum_<CoveringKind>(m, "CoveringKind", "Where the barrier points come from ([safety] covering).")
      .value("footprint", CoveringKind::kFootprint)
      .value("paper", CoveringKind::kPaper)
      .value("points", CoveringKind::kPoints);

  py::class_<CoveringSpec>(m, "CoveringSpec", "[safety] covering: how each body's box is covered by discs.")
      .def_readonly("kind", &CoveringSpec::kind)
      .def_readonly("tractor_discs", &CoveringSpec::tractor_discs, "0 = automatic")
      .def_readonly("trailer_discs", &CoveringSpec::trailer_discs, "0 = automatic")
      .def_readonly("tolerance", &CoveringSpec::tolerance,
                    "automatic count: radius <= (1 + tolerance) x half the box's width")
      .def_readonly("margin", &CoveringSpec::margin, "rho = covering radius + margin [m]");

  py::class_<mcbf::BackupSpec>(m, "BackupSpec", "The backup check's settings ([safety.backup]).")
      .def_readonly("enabled", &mcbf::BackupSpec::enabled, "off: the paper's filter")
      .def_readonly("horizon", &mcbf::BackupSpec::horizon, "[s] the longest manoeuvre checked")
      .def_readonly("stop_speed", &mcbf::BackupSpec::stop_speed, "[m/s]")
      .def_readonly("substep", &mcbf::BackupSpec::substep, "[s]; 0 = simulation.substep");

  py::class_<SafetySpec>(m, "SafetySpec", "The safety filter's settings ([safety]).")
      .def_readonly("scheme", &SafetySpec::scheme)
      .def_readonly("period", &SafetySpec::period, "[s]; 0 = the MPC's ts")
      .def_readonly("gain_form", &SafetySpec::gain_form)
      .def_readonly("covering", &SafetySpec::covering)
      .def_readonly("points", &SafetySpec::points,
                    "the [[safety.points]] given (covering kind points; empty otherwise). The points in use:\n"
                    "Scenario.barrier_points")
      .def_readonly("msttr_gains", &SafetySpec::msttr_gains)
      .def_readonly("ssttr_gains", &SafetySpec::ssttr_gains)
      .def_readonly("ecbf_gains", &SafetySpec::ecbf_gains)
      .def_readonly("speed_weight", &SafetySpec::speed_weight,
                    "gamma [s^2] of h - gamma v^2 on the points whose rows could steer but not brake")
      .def_readonly("state_limits", &SafetySpec::state_limits)
      .def_readonly("state_limit_gains", &SafetySpec::state_limit_gains)
      .def_readonly("slack_weight", &SafetySpec::slack_weight)
      .def_readonly("qp_max_iterations", &SafetySpec::qp_max_iterations)
      .def_readonly("backup", &SafetySpec::backup)
      .def("gains", &SafetySpec::gains, py::arg("model"), py::return_value_policy::reference_internal);

  py::class_<SimulationSpec>(m, "SimulationSpec", "The closed-loop simulation's settings ([simulation]).")
      .def_readonly("duration", &SimulationSpec::duration, "[s]")
      .def_readonly("substep", &SimulationSpec::substep, "plant integration step and recording grid [s]")
      .def_readonly("seed", &SimulationSpec::seed, "of the simulated world's noise ([sensing])");

  py::class_<CampaignRange>(m, "CampaignRange", "A [campaign] range: key = [low, high].")
      .def_readonly("key", &CampaignRange::key)
      .def_readonly("low", &CampaignRange::low)
      .def_readonly("high", &CampaignRange::high)
      .def("__repr__", [](const CampaignRange& c) {
        return "CampaignRange('" + c.key + "', " + toml_text::format_double(c.low) + ", " +
               toml_text::format_double(c.high) + ")";
      });

  py::class_<Scenario>(m, "Scenario",
                       "A validated scenario (docs/scenario-format.md). Read-only: change a scenario through "
                       "mcbf.scenario.load(name, overrides), which validates the result.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("source", &Scenario::source, "the file it came from")
      .def_readonly("model", &Scenario::model)
      .def_readonly("vehicle", &Scenario::vehicle, "MsttrParams: l1, l2, limits, footprints")
      .def_readonly("initial", &Scenario::initial)
      .def_readonly("reference", &Scenario::reference)
      .def_readonly("mpc", &Scenario::mpc)
      .def_readonly("safety", &Scenario::safety)
      .def_readonly("simulation", &Scenario::simulation)
      .def_readonly("obstacles", &Scenario::obstacles, "list of Obstacle")
      .def_readonly("campaign", &Scenario::campaign, "list of CampaignRange")
      .def_property_readonly(
          "barrier_points", [](const Scenario& s) { return resolve_covering(s); },
          "list of BarrierPointSpec: the covering resolved against the vehicle's boxes (safety.covering, or the\n"
          "[[safety.points]] given), each box ([vehicle] grown by safety.uncertainty.footprint, and [plant]'s)\n"
          "proved inside its body's discs")
      .def_property_readonly(
          "ecbf_points", [](const Scenario& s) { return ecbf_covering(s); },
          "list of BarrierPointSpec: the points of the paper's ECBF baseline (the tractor's only)")
      .def(
          "covering_summary",
          [](const Scenario& s, py::object scheme) {
            return covering_summary(s, scheme.is_none() ? s.safety.scheme : scheme.cast<SafetyScheme>());
          },
          py::arg("scheme") = py::none(),
          "One line saying what keeps each body clear under the scheme (the scenario's own by default)")
      .def_property_readonly(
          "ssttr_params", [](const Scenario& s) { return ssttr_params(s.vehicle); },
          "SsttrParams: the matching subset of vehicle")
      .def_property_readonly(
          "plant_vehicle", [](const Scenario& s) { return plant_params(s); },
          "MsttrParams of the simulated vehicle: vehicle with the [plant] table's differences")
      .def_property_readonly(
          "realistic", [](const Scenario& s) { return s.plant.any() || s.sensing.any() || s.actuation.any(); },
          "the simulated world differs from the controller's model ([plant], [sensing], [actuation])")
      .def_property_readonly(
          "declares_uncertainty",
          [](const Scenario& s) {
            return s.safety.uncertainty.any() ||
                   std::any_of(s.obstacles.begin(), s.obstacles.end(),
                               [](const mcbf::Obstacle& o) { return mcbf::declares_error(o); });
          },
          "[safety.uncertainty] or an obstacle's own error declares some uncertainty: the filter's clearances "
          "carry margins")
      .def(
          "to_toml", [](const Scenario& s) { return to_toml(s); },
          "The scenario as TOML with every key written; parse_scenario(s.to_toml()) reproduces it exactly.")
      .def("__repr__",
           [](const Scenario& s) {
             std::ostringstream o;
             o << "<Scenario '" << s.name << "' from " << s.source << ": " << to_string(s.model) << ", "
               << to_string(s.safety.scheme) << ", " << s.obstacles.size() << " obstacles>";
             return o.str();
           })
      .def(py::pickle([](const Scenario& s) { return py::make_tuple(to_toml(s), s.source); },
                      [](const py::tuple& t) {
                        if (t.size() != 2) throw std::runtime_error("Scenario: bad pickle state");
                        return parse_scenario(t[0].cast<std::string>(), t[1].cast<std::string>());
                      }));

  m.def("load_scenario", &load_scenario, py::arg("path"),
        "Reads and validates a scenario file (or a shipped name); raises ScenarioError naming the file, key and "
        "problem.");
  m.def("find_scenario", &find_scenario, py::arg("name_or_path"), py::arg("extra_dirs") = std::vector<std::string>{},
        "The file a scenario argument means (a file, or a shipped name looked up in extra_dirs first, then "
        "scenario_dirs()); raises ScenarioError listing the shipped names for an unknown one.");
  m.def("shipped_scenarios", &shipped_scenarios, py::arg("extra_dirs") = std::vector<std::string>{},
        "Names of the shipped scenarios in extra_dirs and scenario_dirs(), sorted.");
  m.def("scenario_dirs", &scenario_dirs, py::arg("extra_dirs") = std::vector<std::string>{},
        "The folders searched for shipped scenarios, in order (those that exist).");
  m.def("parse_scenario", &parse_scenario, py::arg("text"), py::arg("source") = "<string>",
        "Parses scenario TOML text; `source` names it in error messages.");
  m.def(
      "scenario_to_toml", [](const Scenario& s) { return to_toml(s); }, py::arg("scenario"),
      "The scenario as TOML with every key written out.");
  m.def(
      "toml_loads",
      [](const std::string& text, const std::string& source) {
        return to_python(toml_text::parse(text, source), "", source);
      },
      py::arg("text"), py::arg("source") = "<string>",
      "TOML text to a dict with toml++ (the scenario parser's reader); syntax errors raise ScenarioError.");
  m.def(
      "toml_dumps", [](const py::dict& doc) { return toml_text::emit(to_table(doc, "")); }, py::arg("doc"),
      "A dict as TOML text, numbers in their shortest exact form, keys in the order of docs/scenario-format.md.");
}
