#pragma once
// Validated conversion between the LCM messages (msgs/*.lcm) and the library's types, shared by
// mcbf-controller, mcbf-plant and the tests. Reading never throws and never trusts a field: every
// message is checked (model, sizes, counts, finiteness, radius) and a rejection is a reason code,
// so the daemon can count it, log it and stay up. Writing fills a message the caller keeps across
// calls: once the vectors and strings have grown to their size, encoding does not allocate.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "mcbf/command_t.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/diagnostics_t.hpp"
#include "mcbf/obstacle.hpp"
#include "mcbf/obstacles_t.hpp"
#include "mcbf/scenario.hpp"
#include "mcbf/state_t.hpp"

namespace mcbf::lcm_io {

/// Default channel names (UPPER_SNAKE, as in Drake's lcmtypes).
constexpr const char* kStateChannel = "MCBF_STATE";
constexpr const char* kObstaclesChannel = "MCBF_OBSTACLES";
constexpr const char* kCommandChannel = "MCBF_COMMAND";
constexpr const char* kDiagnosticsChannel = "MCBF_DIAGNOSTICS";
constexpr const char* kTrajectoryChannel = "MCBF_PLANT_TRAJECTORY";

/// Why a message was refused (kNone: accepted).
enum class Rejection : int {
  kNone = 0,
  kDecode,       ///< not a message of the channel's type (bad fingerprint, truncated)
  kModel,        ///< model field is not the model the receiver runs
  kSize,         ///< nx / nu does not match the model, or an array length disagrees with its count
  kNonFinite,    ///< a NaN or an infinity in a value
  kRadius,       ///< an obstacle radius <= 0
  kCount,        ///< count < 0, or more obstacles than the receiver's buffer holds
  kTime,         ///< utime < 0
};

inline const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "none";
    case Rejection::kDecode: return "decode_failure";
    case Rejection::kModel: return "model_mismatch";
    case Rejection::kSize: return "size_mismatch";
    case Rejection::kNonFinite: return "non_finite";
    case Rejection::kRadius: return "radius_not_positive";
    case Rejection::kCount: return "count_out_of_range";
    case Rejection::kTime: return "negative_utime";
  }
  return "unknown";
}

/// Decodes raw bytes into `msg`; false unless the bytes are exactly one message of this type.
template <class Msg>
bool decode(const void* data, int size, Msg& msg) {
  if (data == nullptr || size <= 0) return false;
  return msg.decode(data, 0, size) == size;
}

/// The state_t model code of a model: ModelKind's value (0 MSTTR, 1 SSTTR).
template <class Model>
constexpr int8_t model_code() {
  return static_cast<int8_t>(ScenarioModel<Model>::kKind);
}

/// Reads a state for `Model`; x is written only when the message is accepted.
template <class Model>
Rejection read_state(const state_t& msg, typename Model::State& x) {
  if (msg.utime < 0) return Rejection::kTime;
  if (msg.model != model_code<Model>()) return Rejection::kModel;
  if (msg.nx != Model::kNx || static_cast<int>(msg.x.size()) != Model::kNx) return Rejection::kSize;
  for (int i = 0; i < Model::kNx; ++i)
    if (!std::isfinite(msg.x[i])) return Rejection::kNonFinite;
  for (int i = 0; i < Model::kNx; ++i) x[i] = msg.x[i];
  return Rejection::kNone;
}

/// Reads obstacles into out[0, count); at most `capacity` of them. The whole message is refused
/// when any disc is not finite or has radius <= 0: a perception message with a NaN is not trusted
/// in part. out and count are written only when the message is accepted.
inline Rejection read_obstacles(const obstacles_t& msg, Obstacle* out, int capacity, int& count) {
  if (msg.utime < 0) return Rejection::kTime;
  if (msg.count < 0 || msg.count > capacity) return Rejection::kCount;
  const std::size_t n = static_cast<std::size_t>(msg.count);
  if (msg.x.size() != n || msg.y.size() != n || msg.radius.size() != n || msg.vx.size() != n || msg.vy.size() != n)
    return Rejection::kSize;
  for (std::size_t j = 0; j < n; ++j) {
    if (!(std::isfinite(msg.x[j]) && std::isfinite(msg.y[j]) && std::isfinite(msg.radius[j]) &&
          std::isfinite(msg.vx[j]) && std::isfinite(msg.vy[j])))
      return Rejection::kNonFinite;
    if (!(msg.radius[j] > 0.0)) return Rejection::kRadius;
  }
  for (std::size_t j = 0; j < n; ++j) out[j] = Obstacle{msg.x[j], msg.y[j], msg.radius[j], msg.vx[j], msg.vy[j]};
  count = msg.count;
  return Rejection::kNone;
}

/// Reads a command's applied input for `Model` (the plant's side).
template <class Model>
Rejection read_command(const command_t& msg, typename Model::Input& u) {
  if (msg.nu != Model::kNu || static_cast<int>(msg.u_safe.size()) != Model::kNu ||
      static_cast<int>(msg.u_nom.size()) != Model::kNu)
    return Rejection::kSize;
  for (int i = 0; i < Model::kNu; ++i)
    if (!std::isfinite(msg.u_safe[i])) return Rejection::kNonFinite;
  for (int i = 0; i < Model::kNu; ++i) u[i] = msg.u_safe[i];
  return Rejection::kNone;
}

template <class Model>
void write_state(int64_t utime, int64_t seq, const typename Model::State& x, state_t& msg) {
  msg.utime = utime;
  msg.seq = seq;
  msg.model = model_code<Model>();
  msg.nx = Model::kNx;
  msg.x.resize(Model::kNx);
  for (int i = 0; i < Model::kNx; ++i) msg.x[i] = x[i];
}

/// Obstacles at time utime (positions as given: the caller advances them).
inline void write_obstacles(int64_t utime, const Obstacle* obstacles, int count, obstacles_t& msg) {
  msg.utime = utime;
  msg.count = count;
  msg.x.resize(count);
  msg.y.resize(count);
  msg.radius.resize(count);
  msg.vx.resize(count);
  msg.vy.resize(count);
  for (int j = 0; j < count; ++j) {
    msg.x[j] = obstacles[j].x;
    msg.y[j] = obstacles[j].y;
    msg.radius[j] = obstacles[j].radius;
    msg.vx[j] = obstacles[j].vx;
    msg.vy[j] = obstacles[j].vy;
  }
}

template <class Model>
void write_command(const Command<Model>& c, int64_t utime, int64_t state_seq, int64_t state_utime, command_t& msg) {
  msg.utime = utime;
  msg.state_seq = state_seq;
  msg.state_utime = state_utime;
  msg.nu = Model::kNu;
  msg.u_safe.resize(Model::kNu);
  msg.u_nom.resize(Model::kNu);
  for (int i = 0; i < Model::kNu; ++i) {
    msg.u_safe[i] = c.u_safe[i];
    msg.u_nom[i] = c.u_nom[i];
  }
  msg.status = static_cast<int32_t>(c.status);
  msg.status_text = to_string(c.status);
}

/// Fills diagnostics messages. Barrier names come from the filter as strings; they are rebuilt only
/// when the set of barriers changes (an obstacle appears or leaves), not at every step.
class DiagnosticsWriter {
 public:
  explicit DiagnosticsWriter(int max_barriers = 0) { ids_.reserve(max_barriers); }

  /// The controller-step part of a diagnostics message. `barriers` false (a watchdog command, no
  /// state): no barrier entries.
  template <class Model, class Filter>
  void write(const Command<Model>& c, const Filter& filter, const typename Filter::Result& r, bool barriers,
             int64_t utime, int64_t state_seq, int64_t state_utime, diagnostics_t& msg) {
    msg.utime = utime;
    msg.state_seq = state_seq;
    msg.state_utime = state_utime;
    const int nb = (barriers && c.filtered) ? r.num_barriers : 0;
    bool same = static_cast<int>(ids_.size()) == nb && static_cast<int>(msg.barrier_names.size()) == nb;
    for (int i = 0; i < nb && same; ++i) same = equal(ids_[i], r.barriers[i].id);
    msg.num_barriers = nb;
    msg.barrier_values.resize(nb);
    msg.barrier_margins.resize(nb);
    if (!same) {
      ids_.resize(nb);
      msg.barrier_names.resize(nb);
      for (int i = 0; i < nb; ++i) {
        ids_[i] = r.barriers[i].id;
        msg.barrier_names[i] = filter.barrier_name(r.barriers[i].id);
      }
    }
    for (int i = 0; i < nb; ++i) {
      msg.barrier_values[i] = r.barriers[i].h;
      msg.barrier_margins[i] = r.barriers[i].margin;
    }
    msg.slack = nb > 0 ? r.slack : 0.0;
    msg.controller_status = static_cast<int32_t>(c.status);
    msg.controller_status_text = to_string(c.status);
    msg.mpc_status = static_cast<int32_t>(c.mpc_status);
    msg.filter_status = static_cast<int32_t>(c.filter_status);
    msg.mpc_ran = c.mpc_ran ? 1 : 0;
    msg.guarantee_holds = c.guarantee_holds ? 1 : 0;
    msg.mpc_iterations = c.mpc_iterations;
    msg.filter_iterations = c.filter_iterations;
    msg.mpc_time_us = c.mpc_time_us;
    msg.filter_time_us = c.filter_time_us;
    msg.step_time_us = c.step_time_us;
  }

 private:
  static bool equal(const BarrierId& a, const BarrierId& b) {
    return a.kind == b.kind && a.spec == b.spec && a.obstacle == b.obstacle && a.upper == b.upper;
  }
  std::vector<BarrierId> ids_;
};

}  // namespace mcbf::lcm_io
