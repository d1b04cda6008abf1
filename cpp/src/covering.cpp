// A scenario's covering resolved against its vehicle's boxes, and proved (scenario/covering.hpp).
#include "mcbf/scenario/covering.hpp"

#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcbf/model/covering.hpp"

namespace mcbf {

namespace {

std::string source_of(const Scenario& s) { return s.source.empty() ? std::string("<scenario>") : s.source; }

[[noreturn]] void fail(const Scenario& s, const std::string& key, const std::string& problem) {
  throw ScenarioError(source_of(s) + ": " + key + ": " + problem);
}

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g m", v);
  return buf;
}

/// Refuses `points` unless they cover every box (of body `only`, when given).
void prove(const Scenario& s, const std::vector<BarrierPointSpec>& points, const std::string& key,
           const std::string& advice, std::optional<Body> only = std::nullopt) {
  for (const CoveredBox& c : boxes_to_cover(s)) {
    if (only && c.body != *only) continue;
    if (const auto why = coverage_gap(c.name, c.box, c.body, body_discs(points, c.body)))
      fail(s, key, *why + ". " + advice);
  }
}

void check_capacity(const Scenario& s, const std::vector<BarrierPointSpec>& points, const std::string& key,
                    const std::string& advice) {
  if (points.size() > static_cast<std::size_t>(kMaxBarrierPoints))
    fail(s, key,
         std::to_string(points.size()) + " barrier points; the filter holds at most " +
             std::to_string(kMaxBarrierPoints) + " for both bodies together (" + advice + ")");
}

const char* const kDefaultAdvice =
    "Leave safety.covering and [[safety.points]] out for the default, the footprint covering of the vehicle's own "
    "boxes";

}  // namespace

std::vector<CoveredBox> boxes_to_cover(const Scenario& s) {
  std::vector<CoveredBox> boxes;
  const double grow = s.safety.uncertainty.footprint;
  const std::optional<Footprint>* plant[kNumBodies] = {&s.plant.tractor, &s.plant.trailer};
  for (int b = 0; b < kNumBodies; ++b) {
    const Body body = static_cast<Body>(b);
    const std::string who = body_name(body);
    const Footprint& own = body == Body::kTractor ? s.vehicle.tractor : s.vehicle.trailer;
    boxes.push_back({body, grown_footprint(own, grow),
                     "the " + who + "'s box" + (grow > 0 ? " grown by safety.uncertainty.footprint" : "")});
    if (*plant[b]) boxes.push_back({body, **plant[b], "[plant]'s " + who + " box"});
  }
  return boxes;
}

Footprint covering_box(const Scenario& s, Body body) {
  bool first = true;
  Footprint out;
  for (const CoveredBox& c : boxes_to_cover(s)) {
    if (c.body != body) continue;
    out = first ? c.box : enclosing_footprint(out, c.box);
    first = false;
  }
  return out;
}

std::vector<BarrierPointSpec> resolve_covering(const Scenario& s) {
  const SafetySpec& sf = s.safety;
  std::vector<BarrierPointSpec> points;
  switch (sf.covering.kind) {
    case CoveringKind::kFootprint: {
      if (!sf.points.empty())
        fail(s, "safety.points",
             std::to_string(sf.points.size()) +
                 " points given with safety.covering.kind = footprint, which computes its own; set the kind to "
                 "points to use them");
      try {
        points = covering_points(covering_box(s, Body::kTractor), covering_box(s, Body::kTrailer), sf.covering,
                                 "safety.covering");
      } catch (const std::invalid_argument& e) {
        throw ScenarioError(source_of(s) + ": " + e.what());
      }
      check_capacity(s, points, "safety.covering", "raise safety.covering.tolerance or give the discs per body");
      // Covered by construction; proved all the same, as every covering is.
      prove(s, points, "safety.covering", "This is a defect of the footprint covering");
      return points;
    }
    case CoveringKind::kPaper:
      if (!sf.points.empty())
        fail(s, "safety.points",
             std::to_string(sf.points.size()) +
                 " points given with safety.covering = \"paper\"; set the kind to points to use them");
      points = paper_points();
      prove(s, points, "safety.covering = \"paper\"",
            std::string("The paper's discs (3.6 m and 2 m about the rear axles) cover only small boxes. ") +
                kDefaultAdvice);
      return points;
    case CoveringKind::kPoints:
      if (sf.points.empty()) fail(s, "safety.covering", "\"points\" needs [[safety.points]]");
      points = sf.points;
      check_capacity(s, points, "safety.points", "fewer points");
      prove(s, points, "safety.points",
            std::string("Add a point or raise a clearance. ") + kDefaultAdvice + " (safety.covering = \"footprint\")");
      return points;
  }
  fail(s, "safety.covering", "unknown kind");
}

std::vector<BarrierPointSpec> ecbf_covering(const Scenario& s) {
  // The covering as resolved, so that a contradiction (points beside another kind) is refused here too.
  const std::vector<BarrierPointSpec> resolved = resolve_covering(s);
  std::vector<BarrierPointSpec> points;
  if (s.safety.covering.kind == CoveringKind::kFootprint) {
    points.push_back(
        {Body::kTractor, 0.0, reference_disc_radius(covering_box(s, Body::kTractor)) + s.safety.covering.margin});
  } else {
    for (const BarrierPointSpec& p : resolved)
      if (p.body == Body::kTractor) points.push_back(p);
  }
  prove(s, points, "safety.covering", "The ECBF keeps its tractor points only", Body::kTractor);
  return points;
}

std::string covering_summary(const Scenario& s, SafetyScheme scheme) {
  if (scheme == SafetyScheme::kNone) return "scheme none: no barrier; nothing keeps the vehicle clear";
  const CoveringKind kind = s.safety.covering.kind;
  const std::vector<BarrierPointSpec> points = scheme == SafetyScheme::kEcbf ? ecbf_covering(s) : resolve_covering(s);
  const char* what = kind == CoveringKind::kFootprint ? " (each body's own box)"
                     : kind == CoveringKind::kPaper   ? " (the paper's discs about the rear axles)"
                                                      : " ([[safety.points]])";
  std::string out = std::string("covering ") + to_string(kind) + what;
  if (scheme == SafetyScheme::kEcbf) out += ", scheme ecbf";
  out += ":";
  for (int b = 0; b < kNumBodies; ++b) {
    const Body body = static_cast<Body>(b);
    const std::vector<AxisDisc> discs = body_discs(points, body);
    out += std::string(b ? "; " : " ") + body_name(body);
    if (discs.empty()) {
      out += " unprotected (no barrier: the paper's ECBF baseline)";
      continue;
    }
    bool same = true;
    for (const AxisDisc& d : discs) same = same && d.radius == discs.front().radius;
    out += " " + std::to_string(discs.size()) + (discs.size() == 1 ? " disc" : " discs");
    if (same) {
      out += " of rho " + metres(discs.front().radius);
    } else {
      out += " (rho";
      for (const AxisDisc& d : discs) out += " " + metres(d.radius) + " at " + metres(d.offset);
      out += ")";
    }
    out += " over its box " + footprint_text(covering_box(s, body));
  }
  return out;
}

}  // namespace mcbf
