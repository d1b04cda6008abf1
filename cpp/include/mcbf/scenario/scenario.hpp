#pragma once
// A scenario: everything one closed-loop experiment needs, as read from a TOML file (scenarios/*.toml,
// format in docs/scenario-format.md). Plain data: the controller and the simulator turn it into the
// configurations of the model, reference, MPC and safety filter. The paper's values are the defaults.
// Both the C++ apps and Python (through the bindings) read scenarios with this one parser, so a file
// means the same thing everywhere and is validated in one place.

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mcbf/cbf/backup_settings.hpp"
#include "mcbf/cbf/degree_gains.hpp"
#include "mcbf/model/body.hpp"
#include "mcbf/model/covering.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/model/ssttr.hpp"
#include "mcbf/scenario/search.hpp"

namespace mcbf {

/// A scenario file that cannot be used. what() names the file, the key and the problem, e.g.
/// "scenarios/turn90.toml: obstacles[2].radius = -1: expected a number > 0".
class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class ModelKind : int { kMsttr = 0, kSsttr = 1 };
enum class SafetyScheme : int { kMultiCbf = 0, kEcbf = 1, kNone = 2 };
enum class GainForm : int { kNested = 0, kCoefficients = 1 };
/// What the MPC tracks: the reference at the vehicle's progress along the path (the default), or at
/// the clock time since the start (the paper's eq. 31 read literally).
enum class ReferenceMode : int { kProgress = 0, kTime = 1 };

/// The names used in scenario files and on the command line: "msttr", "ssttr"; "multi-cbf", "ecbf",
/// "none"; "nested", "coefficients"; "progress", "time".
const char* to_string(ModelKind);
const char* to_string(SafetyScheme);
const char* to_string(GainForm);
const char* to_string(ReferenceMode);
/// The inverse of to_string; false (and `out` untouched) for an unknown name.
bool from_string(std::string_view name, ModelKind& out);
bool from_string(std::string_view name, SafetyScheme& out);
bool from_string(std::string_view name, GainForm& out);
bool from_string(std::string_view name, ReferenceMode& out);

/// One segment of the reference path: a straight line (turn_deg == 0, arc_radius unused) or a circular
/// arc of the given radius turning by turn_deg (positive = left).
struct PathSegmentSpec {
  double line = 0.0;        ///< length of a straight segment [m] (> 0 for a line)
  double arc_radius = 0.0;  ///< radius of an arc [m] (> 0 for an arc)
  double turn_deg = 0.0;    ///< signed turn of an arc [deg]
  bool is_arc() const { return arc_radius > 0.0; }
};

struct ReferenceSpec {
  std::array<double, 3> start{0.0, 0.0, 0.0};     ///< x [m], y [m], heading [rad]
  double speed = 4.0;                             ///< cruise speed [m/s]
  double initial_speed = 4.0;                     ///< speed at t = 0 [m/s]
  double transition_length = 0.0;                 ///< clothoid length [m]; 0 = the shortest the ω1 limit allows
  bool stop_at_end = true;                        ///< brake to a stop at the end of the path
  ReferenceMode mode = ReferenceMode::kProgress;  ///< what the MPC's horizon is indexed by
  std::vector<PathSegmentSpec> segments;
};

/// The local detour around an obstructed path (the [detour] table; tracking/detour.hpp), used with
/// reference.mode = "progress".
struct DetourSpec {
  bool enabled = true;
  std::vector<double> offsets{0.5, 1.0, 1.5, 2.5, 4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 13.0};  ///< |offsets| tried [m]
  double trigger_depth = 0.5;   ///< a conflict this deep into a safety distance obstructs the path [m]
  bool level_sets = false;      ///< a candidate must also stay inside every level set of the filter's barriers
  int candidates_per_step = 2;  ///< candidates tried per control step while searching
  double max_curvature = 0.08;  ///< curvature an offset's ramps may add [1/m]
  double lookahead = 60.0;      ///< path checked ahead [m]
  double check_period = 1.0;    ///< between checks [s]
  double margin = 0.3;          ///< added to every safety distance in the checks [m]
  double rejoin = 10.0;         ///< path followed after the ramp back [m]
  /// The look-ahead runs after the step's command is out (Controller::plan(), the daemon's planner
  /// thread), not inside step(): the command's latency excludes it; what it finds is used from the
  /// next MPC step. false: inside step(), before the MPC.
  bool deferred = true;
};

/// How the controller judges its own progress along the path (the [progress] table).
struct ProgressSpec {
  double blocked_after = 3.0;       ///< [s] without progress while the filter holds the vehicle: blocked
  double min_progress = 0.5;        ///< [m] along the path that counts as progress within blocked_after
  double finish_distance = 2.0;     ///< [m] the tractor within this of the path's end: finished
  double speed_margin = 0.02;       ///< the MPC keeps v within this fraction over the reference's speed
  double max_path_distance = 20.0;  ///< [m] farther from the path: lost, brake to a stop, blocked
  double max_heading_error = 1.75;  ///< [rad] the tractor turned farther from the path's direction: the same
};

/// The initial state relative to the reference's start: offsets to the left of the path and in heading,
/// and optionally absolute values of individual states (by name) that override the rest.
struct InitialSpec {
  double lateral_offset = 0.0;       ///< [m], positive to the left of the start heading
  double heading_offset = 0.0;       ///< [rad]
  double longitudinal_offset = 0.0;  ///< [m], along the start heading
  std::optional<double> speed;       ///< [m/s]; default: the reference's initial speed
  std::optional<double> psi;         ///< [rad]; default 0
};

/// MPC weights for one model (diagonals of Q, P, R).
struct MpcWeights {
  std::vector<double> q, p, r;
};

struct MpcSpec {
  int horizon = 5;
  double ts = 0.2;              ///< sampling time [s]
  int qp_max_iterations = 200;  ///< cap on the MPC QP's active-set steps per solve (bounds the step's work)
  MpcWeights msttr{{1, 1, 0.5, 0, 0.05, 0.1, 0, 0}, {1, 1, 0.5, 0, 0.05, 0.1, 0, 0}, {0.01, 0.05, 0.05}};
  MpcWeights ssttr{{1, 1, 0.5, 0.5, 0.5}, {1, 1, 0.5, 0.5, 0.5}, {0.01, 0.05}};
  const MpcWeights& weights(ModelKind m) const { return m == ModelKind::kMsttr ? msttr : ssttr; }
};

/// A point fixed on a body that gets one barrier per obstacle: h = |p − o|² − (clearance + radius)².
struct BarrierPointSpec {
  Body body = Body::kTractor;
  double offset = 0.0;     ///< ahead of the body's reference point [m]
  double clearance = 3.6;  ///< ρ [m]
};

/// Where the barrier points come from ([safety] covering). Whatever the kind, the points must cover
/// every box of the vehicle (resolve_covering, scenario/covering.hpp, refuses them otherwise).
enum class CoveringKind {
  kFootprint,  ///< the default: equal discs on each body's axis computed from its own box
  kPaper,      ///< the paper's two points: the rear axles, ρ1 = 3.6 m, ρ2 = 2.0 m (they cover only
               ///< small boxes: on a 2 m wide body, 3.46 m either side of the tractor's axle and
               ///< 1.73 m of the trailer's)
  kPoints,     ///< the [[safety.points]] as given (SafetySpec::points)
};
const char* to_string(CoveringKind);
bool from_string(std::string_view name, CoveringKind& out);

/// [safety] covering: how the vehicle's boxes are covered by discs.
struct CoveringSpec {
  /// The vehicle's own boxes, covered (docs/covering.md).
  CoveringKind kind = CoveringKind::kFootprint;
  /// kFootprint: discs per body; 0 = the fewest whose radius is within `tolerance` of half the width.
  int tractor_discs = 0, trailer_discs = 0;
  /// The automatic count: radius <= (1 + tolerance) × half the box's width.
  double tolerance = kDefaultCoveringTolerance;
  /// ρ = the covering radius + margin [m]: room for the sampled-data step.
  double margin = kDefaultCoveringMargin;
};

/// The paper's barrier points: each body's rear axle, ρ1 = 3.6 m (tractor), ρ2 = 2.0 m (trailer).
inline std::vector<BarrierPointSpec> paper_points() { return {{Body::kTractor, 0.0, 3.6}, {Body::kTrailer, 0.0, 2.0}}; }

/// The footprint covering's barrier points (kFootprint): each body's equal discs, ρ = radius + margin.
/// Throws std::invalid_argument naming `where` when a box needs more discs than a body may have.
inline std::vector<BarrierPointSpec> covering_points(const Footprint& tractor, const Footprint& trailer,
                                                     const CoveringSpec& c, const std::string& where) {
  std::vector<BarrierPointSpec> points;
  const Footprint* boxes[kNumBodies] = {&tractor, &trailer};
  const int given[kNumBodies] = {c.tractor_discs, c.trailer_discs};
  for (int b = 0; b < kNumBodies; ++b) {
    const Body body = static_cast<Body>(b);
    for (const AxisDisc& d :
         covering_discs(*boxes[b], given[b], c.tolerance, c.margin, where + " (" + body_name(body) + ")"))
      points.push_back({body, d.offset, d.radius});
  }
  return points;
}

/// One number per state, by the model's state names ("x1", "theta", "psi", ...); absent = 0.
struct PerState {
  std::vector<std::pair<std::string, double>> values;
  double of(std::string_view state) const {
    for (const auto& [name, v] : values)
      if (name == state) return v;
    return 0.0;
  }
  bool any() const {
    for (const auto& nv : values)
      if (nv.second != 0.0) return true;
    return false;
  }
};

/// What the controller is told about how far its model, state estimate and obstacle list may be from
/// the truth ([safety.uncertainty]; cbf/uncertainty.hpp). Zero everywhere (the default): today's filter.
struct UncertaintySpec {
  std::optional<std::array<double, 2>> l1, l2;  ///< intervals the true wheelbases lie in [m]
  PerState state;                               ///< bounds on |estimate − truth| per state
  double obstacle_position = 0.0;               ///< bound on an obstacle's position error (Euclidean) [m]
  double obstacle_radius = 0.0;                 ///< bound on an obstacle's radius error [m]
  double delay = 0.0;                           ///< a command takes effect this long after it is issued [s]
  double measurement_delay = 0.0;               ///< a measurement is this old when it arrives [s]
  /// [m]: each body's box may reach this much farther on every side than [vehicle] says (a
  /// measured vehicle, a load); the covering covers the grown box.
  double footprint = 0.0;
  bool monitor = true;  ///< check each measurement against the model's prediction within these bounds
  bool any() const {
    return l1 || l2 || state.any() || obstacle_position > 0 || obstacle_radius > 0 || delay > 0 ||
           measurement_delay > 0;
  }
};

/// The backup check ([safety.backup]; cbf/backup.hpp): no input is applied unless holding it for the
/// filter's period and braking to a stop after it are verified safe. `enabled = false`: the paper's filter.
struct BackupSpec {
  bool enabled = BackupSettings{}.enabled;
  double horizon = BackupSettings{}.horizon;        ///< [s] the longest manoeuvre checked
  double stop_speed = BackupSettings{}.stop_speed;  ///< [m/s] the manoeuvre counts as stopped below this
  /// [s] RK4 step of the check; 0: simulation.substep (exact for the plant). The period is the filter's.
  double substep = 0.0;
};

struct SafetySpec {
  SafetyScheme scheme = SafetyScheme::kMultiCbf;
  double period = 0.0;  ///< period of the safety filter [s]; 0 = the MPC's ts
  GainForm gain_form = GainForm::kNested;
  CoveringSpec covering{};
  /// The [[safety.points]] given, used with covering.kind = kPoints (empty otherwise). The points in
  /// use, whatever the kind: resolve_covering(scenario) (scenario/covering.hpp).
  std::vector<BarrierPointSpec> points;
  /// Gains per body and relative degree (cbf/degree_gains.hpp says the defaults and why).
  BodyGains msttr_gains = msttr_default_gains();
  BodyGains ssttr_gains = ssttr_default_gains();
  std::vector<double> ecbf_gains{1.0, 2.0};  ///< the paper's K'1, as polynomial coefficients [k0, k1]
  /// γ [s²] of h − γ v² on the points whose rows could steer but not brake (cbf/config.hpp).
  double speed_weight = kDefaultSpeedWeight;
  bool state_limits = true;                         ///< barriers on |δ1|, |δ2|, |ψ|
  std::vector<double> state_limit_gains{2.0, 2.0};  ///< nested gains per level (as many as needed)
  double slack_weight = 1e6;
  int qp_max_iterations = 200;  ///< cap on the safety QP's active-set steps per solve (bounds the step's work)
  UncertaintySpec uncertainty{};
  BackupSpec backup{};
  const BodyGains& gains(ModelKind m) const { return m == ModelKind::kMsttr ? msttr_gains : ssttr_gains; }
};

struct SimulationSpec {
  double duration = 40.0;  ///< [s]
  double substep = 0.01;   ///< plant integration step and recording grid [s]
  int64_t seed = 0;        ///< of the simulated world's noise ([sensing]); the same seed, the same run
};

/// The simulated vehicle where it differs from the controller's model ([plant]): the in-process
/// simulator and mcbf-plant integrate and judge this vehicle; the controller keeps [vehicle].
struct PlantSpec {
  std::optional<double> l1, l2;               ///< [m]
  std::optional<Footprint> tractor, trailer;  ///< the rectangles the judge measures clearance from
  bool any() const { return l1 || l2 || tractor || trailer; }
};

/// What the controller is given of the simulated world ([sensing]; sim/sensing.hpp). Noise is
/// Gaussian, truncated at `clip` standard deviations, so a declared bound of clip·σ covers it.
struct SensingSpec {
  PerState state_noise;                  ///< σ per state
  double obstacle_position_noise = 0.0;  ///< σ per axis [m]
  double obstacle_radius_noise = 0.0;    ///< σ [m]
  double clip = 3.0;                     ///< truncation of every noise [σ]
  double delay = 0.0;                    ///< age of each measurement when the controller gets it [s]
  double drop_probability = 0.0;         ///< a control instant's measurement lost: the last command is held
  bool any() const {
    return state_noise.any() || obstacle_position_noise > 0 || obstacle_radius_noise > 0 || delay > 0 ||
           drop_probability > 0;
  }
};

/// How the simulated vehicle carries out a command ([actuation]; sim/actuation.hpp).
struct ActuationSpec {
  double delay = 0.0;  ///< a command takes effect this long after it is computed [s]
  double lag = 0.0;    ///< first-order lag time constant of every input [s] (0: none)
  bool any() const { return delay > 0 || lag > 0; }
};

/// Ranges for randomised campaigns, "key" = [low, high] (`mcbf campaign`); kept as written.
struct CampaignRange {
  std::string key;
  double low = 0.0, high = 0.0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  ///< the file it came from (or "<string>")
  ModelKind model = ModelKind::kMsttr;
  MsttrParams vehicle{};  ///< l1, l2, limits (the SSTTR uses the matching subset), footprints
  InitialSpec initial{};
  ReferenceSpec reference{};
  ProgressSpec progress{};
  DetourSpec detour{};
  MpcSpec mpc{};
  SafetySpec safety{};
  SimulationSpec simulation{};
  PlantSpec plant{};
  SensingSpec sensing{};
  ActuationSpec actuation{};
  std::vector<Obstacle> obstacles;
  std::vector<CampaignRange> campaign;
};

/// The simulated vehicle's parameters: the controller's, with [plant]'s differences.
inline MsttrParams plant_params(const Scenario& s) {
  MsttrParams p = s.vehicle;
  if (s.plant.l1) p.l1 = *s.plant.l1;
  if (s.plant.l2) p.l2 = *s.plant.l2;
  if (s.plant.tractor) p.tractor = *s.plant.tractor;
  if (s.plant.trailer) p.trailer = *s.plant.trailer;
  return p;
}

/// The SSTTR's parameters: the matching subset of the scenario's vehicle (δ2 and its limits unused).
inline SsttrParams ssttr_params(const MsttrParams& v) {
  SsttrParams p;
  p.l1 = v.l1;
  p.l2 = v.l2;
  p.limits.v_max = v.limits.v_max;
  p.limits.a_max = v.limits.a_max;
  p.limits.psi_max = v.limits.psi_max;
  p.limits.delta1_max = v.limits.delta1_max;
  p.limits.omega1_max = v.limits.omega1_max;
  p.tractor = v.tractor;
  p.trailer = v.trailer;
  return p;
}

namespace detail {
// The library's side of load_scenario; `installed` is installed_scenario_dir() of the caller (search.hpp).
Scenario load_scenario(const std::string& name_or_path, const std::string& installed);
}  // namespace detail

/// Reads and validates a scenario: a file, or a shipped name such as "turn90" (find_scenario in
/// search.hpp; inline so that an installed package's users find its scenarios). Throws ScenarioError
/// naming the file, key and problem (also when the file cannot be read, or the name is no shipped
/// scenario).
inline Scenario load_scenario(const std::string& name_or_path) {
  return detail::load_scenario(name_or_path, installed_scenario_dir());
}
/// Parses scenario text; `source` names it in error messages.
Scenario parse_scenario(const std::string& text, const std::string& source = "<string>");
/// The scenario as TOML text with every key written out (defaults included). Numbers are written
/// in their shortest exact form, so parse_scenario(to_toml(s)) reproduces s exactly: a campaign can
/// write out the exact case it ran.
std::string to_toml(const Scenario& scenario);

}  // namespace mcbf
