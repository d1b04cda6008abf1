#pragma once
// Validated conversion between the LCM messages (msgs/*.lcm) and the library's types, shared by
// mcbf-controller, mcbf-plant and the tests. Reading never throws and never trusts a field: every
// message is checked (model, sizes, counts, finiteness, radius) and a rejection is a reason code,
// so the daemon can count it, log it and stay up. Writing fills a message the caller keeps across
// calls: once the vectors and strings have grown to their size, encoding does not allocate.

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "mcbf/command_t.hpp"
#include "mcbf/controller.hpp"
#include "mcbf/controller/command_guard.hpp"
#include "mcbf/diagnostics_t.hpp"
#include "mcbf/model/obstacle.hpp"
#include "mcbf/obstacle_shapes_t.hpp"
#include "mcbf/obstacles_t.hpp"
#include "mcbf/scenario/scenario.hpp"
#include "mcbf/state_t.hpp"
#include "mcbf/trajectory_t.hpp"

namespace mcbf::lcm_io {

/// Default channel names (UPPER_SNAKE, as in Drake's lcmtypes).
constexpr const char* kStateChannel = "MCBF_STATE";
constexpr const char* kObstaclesChannel = "MCBF_OBSTACLES";
constexpr const char* kObstacleShapesChannel = "MCBF_OBSTACLE_SHAPES";
constexpr const char* kCommandChannel = "MCBF_COMMAND";
constexpr const char* kDiagnosticsChannel = "MCBF_DIAGNOSTICS";
constexpr const char* kTrajectoryChannel = "MCBF_PLANT_TRAJECTORY";

/// Why a message was refused (kNone: accepted).
enum class Rejection : int {
  kNone = 0,
  kDecode,     ///< not a message of the channel's type (bad fingerprint, truncated)
  kModel,      ///< model field is not the model the receiver runs
  kSize,       ///< nx / nu does not match the model, or an array length disagrees with its count
  kNonFinite,  ///< a NaN or an infinity in a value
  kRadius,     ///< an obstacle radius <= 0
  kCount,      ///< count < 0, or more obstacles than the receiver's buffer holds
  kTime,       ///< utime < 0
  kKind,       ///< an obstacle kind not disc (0), box (1), polygon (2) or segment (3); a stop manoeuvre not 0 or 1
  kVertices,   ///< a vertex count that does not fit the obstacle's kind
  kShape,      ///< an obstacle that is not a valid shape (Obstacle::validate: not convex, ...)
};

/// How many Rejection values there are (kNone included): the size of a per-reason table.
constexpr int kNumRejections = static_cast<int>(Rejection::kShape) + 1;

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
    case Rejection::kKind: return "unknown_kind";
    case Rejection::kVertices: return "vertex_count";
    case Rejection::kShape: return "invalid_shape";
  }
  return "unknown";
}

/// The field, value and expectation of a rejection in words ("x[3] = nan: expected a finite number"),
/// in fixed storage so that the receive callback formats it without allocating.
struct RejectionDetail {
  char text[160] = "";
  template <class... A>
  void set(const char* fmt, A... args) {
    std::snprintf(text, sizeof text, fmt, args...);
  }
};

/// The LCM wire layout of each message, walked before lcm-gen's decode runs. lcm-gen's C++ decode
/// trusts the counts it reads: it resizes each vector to the count before checking that the bytes
/// are there (a count of 2^31 - 1 allocates 16 GB; a negative count throws std::length_error), its
/// size check `int total = 8 * count` wraps for counts >= 2^28 (and then reads past the buffer), and a
/// string length of 0 or less throws std::length_error. The walk checks every count and string length
/// against the bytes that remain, so that decode only runs on a message whose every field is inside
/// the buffer, and says which field broke the message in the words of python/mcbf/lcm_log.py's walk
/// ("obstacles_t: count = -1 < 0 (byte 20 of 20)"). The layouts mirror msgs/*.lcm field by field
/// (tests/cpp/test_lcm_messages.cpp checks them against lcm-gen's encoder for each type): a new field
/// needs a line here.
namespace wire {

class Cursor {
 public:
  /// `why`, when given, receives the first problem found.
  Cursor(const void* data, int size, const char* type_name, RejectionDetail* why)
      : begin_(static_cast<const uint8_t*>(data)), p_(begin_), size_(size), left_(size), type_(type_name), why_(why) {}

  /// Skips `bytes` bytes of field(s) `what` (false, and stays false, when fewer remain).
  bool skip(int64_t bytes, const char* what) {
    if (!ok_) return false;
    if (bytes > left_)
      return fail("%s needs %lld bytes, %lld left", what, static_cast<long long>(bytes), static_cast<long long>(left_));
    p_ += bytes;
    left_ -= bytes;
    return true;
  }
  /// The 8-byte fingerprint at the start of a message.
  bool hash(int64_t expected) {
    uint64_t h = 0;
    if (!big_endian(8, h, "fingerprint")) return false;
    if (h == static_cast<uint64_t>(expected)) return true;
    p_ -= 8;  // the problem is at the fingerprint's own byte
    left_ += 8;
    return fail("fingerprint %016llx is not that of %s", static_cast<unsigned long long>(h), type_);
  }
  /// A count field `what` (int32, >= 0).
  bool count(int32_t& n, const char* what) {
    if (!i32(n, what)) return false;
    return n >= 0 || fail("%s = %d < 0", what, n);
  }
  /// `n` elements of `bytes` bytes each of field(s) `what` (n >= 0, checked by count()).
  bool array(int32_t n, int bytes, const char* what) {
    if (!ok_) return false;
    const int64_t need = static_cast<int64_t>(n) * bytes;
    if (need > left_)
      return fail("%s (%d × %d bytes) needs %lld bytes, %lld left", what, n, bytes, static_cast<long long>(need),
                  static_cast<long long>(left_));
    return skip(need, what);
  }
  /// An n × m array of `bytes`-byte elements of field `what`, without overflowing the product.
  bool array2(int32_t n, int32_t m, int bytes, const char* what) {
    if (!ok_) return false;
    const int64_t row = static_cast<int64_t>(m) * bytes;
    const unsigned __int128 need = static_cast<unsigned __int128>(n) * static_cast<unsigned __int128>(row);
    if (need > static_cast<unsigned __int128>(left_)) {
      char digits[48];
      return fail("%s (%d × %lld bytes) needs %s bytes, %lld left", what, n, static_cast<long long>(row),
                  decimal(need, digits), static_cast<long long>(left_));
    }
    return skip(static_cast<int64_t>(need), what);
  }
  /// A string: int32 length including the terminating NUL (>= 1), then that many bytes. The text
  /// must end with its NUL, hold no other and be UTF-8: lcm-gen's C++ decode keeps everything up to
  /// the last byte, its encoder writes up to the first NUL, the C and Python decoders differ again
  /// (Python's replaces invalid UTF-8); a string that means different things to different readers
  /// is refused.
  bool string(const char* what) {
    int32_t len = 0;
    if (!i32(len, what)) return false;
    if (len < 1) return fail("%s: string length %d < 1 (it counts the terminating NUL)", what, len);
    const uint8_t* text = p_;
    if (!skip(len, what)) return false;
    if (text[len - 1] != 0 || std::memchr(text, 0, static_cast<size_t>(len - 1)) != nullptr)
      return fail("%s: a string must end with its NUL and hold no other", what);
    const int bad = first_invalid_utf8(text, len - 1);
    if (bad >= 0) return fail("%s: not UTF-8 (byte 0x%02x at byte %d of the string)", what, text[bad], bad);
    return true;
  }
  /// The index of the first byte of `text` that is not part of well-formed UTF-8 (no overlong forms,
  /// no surrogates, nothing above U+10FFFF), or -1.
  static int first_invalid_utf8(const uint8_t* text, int n) {
    for (int i = 0; i < n;) {
      const uint8_t b = text[i];
      int extra = 0;
      uint8_t lo = 0x80, hi = 0xbf;  // the allowed range of the first continuation byte
      if (b < 0x80) extra = 0;
      else if (b >= 0xc2 && b <= 0xdf) extra = 1;
      else if (b >= 0xe0 && b <= 0xef) extra = 2, lo = (b == 0xe0 ? 0xa0 : 0x80), hi = (b == 0xed ? 0x9f : 0xbf);
      else if (b >= 0xf0 && b <= 0xf4) extra = 3, lo = (b == 0xf0 ? 0x90 : 0x80), hi = (b == 0xf4 ? 0x8f : 0xbf);
      else return i;
      if (extra > 0 && i + extra >= n) return i;  // cut short
      for (int k = 1; k <= extra; ++k) {
        const uint8_t c = text[i + k];
        if (k == 1 ? (c < lo || c > hi) : (c < 0x80 || c > 0xbf)) return i;
      }
      i += extra + 1;
    }
    return -1;
  }
  /// Every byte consumed, every field in bounds.
  bool done() {
    if (!ok_) return false;
    return left_ == 0 || fail("%lld bytes after the end of the message", static_cast<long long>(left_));
  }

 private:
  /// Reads `bytes` bytes of field(s) `what` as a big-endian unsigned number (LCM's byte order).
  bool big_endian(int bytes, uint64_t& v, const char* what) {
    if (!skip(bytes, what)) return false;
    v = 0;
    for (const uint8_t* b = p_ - bytes; b < p_; ++b) v = (v << 8) | *b;
    return true;
  }
  bool i32(int32_t& v, const char* what) {
    uint64_t u = 0;
    if (!big_endian(4, u, what)) return false;
    v = static_cast<int32_t>(static_cast<uint32_t>(u));
    return true;
  }
  static const char* decimal(unsigned __int128 v, char (&out)[48]) {
    char* p = out + sizeof out;
    *--p = 0;
    do *--p = static_cast<char>('0' + static_cast<int>(v % 10));
    while ((v /= 10) != 0);
    return p;
  }
  /// Records the first problem, with the byte it was found at (as lcm_log.py: "(byte 12 of 20)").
  template <class... A>
  bool fail(const char* fmt, A... args) {
    ok_ = false;
    if (why_ == nullptr) return false;
    // "<type>: <problem> (byte <at> of <size>)", written piece by piece into the fixed text.
    char* out = why_->text;
    std::size_t room = sizeof why_->text;
    const auto advance = [&](int n) {
      const std::size_t used = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), room - 1);
      out += used;
      room -= used;
    };
    advance(std::snprintf(out, room, "%s: ", type_));
    advance(std::snprintf(out, room, fmt, args...));
    std::snprintf(out, room, " (byte %lld of %d)", static_cast<long long>(p_ - begin_), size_);
    return false;
  }

  const uint8_t* begin_;
  const uint8_t* p_;
  int size_;
  int64_t left_;
  const char* type_;
  RejectionDetail* why_;
  bool ok_ = true;
};

inline bool well_formed(Cursor& c, const state_t*) {
  int32_t nx = 0;
  return c.hash(state_t::getHash()) && c.skip(8 + 8 + 1, "utime, seq, model") && c.count(nx, "nx") &&
         c.array(nx, 8, "x") && c.done();
}

inline bool well_formed(Cursor& c, const obstacles_t*) {
  int32_t n = 0;
  return c.hash(obstacles_t::getHash()) && c.skip(8, "utime") && c.count(n, "count") &&
         c.array(n, 5 * 8, "x, y, radius, vx, vy") && c.array(n, 2 * 8, "position_error, radius_error") && c.done();
}

inline bool well_formed(Cursor& c, const obstacle_shapes_t*) {
  int32_t n = 0, nv = 0;
  return c.hash(obstacle_shapes_t::getHash()) && c.skip(8, "utime") && c.count(n, "count") && c.array(n, 1, "kind") &&
         c.array(n, 7 * 8, "x, y, heading, radius, vx, vy, yaw_rate") && c.array(n, 1, "num_vertices") &&
         c.count(nv, "total_vertices") && c.array(nv, 2 * 8, "vertex_x, vertex_y") &&
         c.array(n, 2 * 8, "position_error, radius_error") && c.done();
}

inline bool well_formed(Cursor& c, const command_t*) {
  int32_t nu = 0;
  return c.hash(command_t::getHash()) && c.skip(3 * 8, "utime, state_seq, state_utime") && c.count(nu, "nu") &&
         c.array(nu, 3 * 8, "u_safe, u_nom, setpoint") && c.skip(1 + 8, "setpoint_valid, period_s") &&
         c.skip(4, "status") && c.string("status_text") &&
         c.skip(8 + 1 + 1, "valid_until_utime, stop_manoeuvre, stop_verified") && c.done();
}

inline bool well_formed(Cursor& c, const diagnostics_t*) {
  int32_t nb = 0, nblk = 0;
  if (!(c.hash(diagnostics_t::getHash()) && c.skip(3 * 8, "utime, state_seq, state_utime") && c.string("scenario") &&
        c.string("model") && c.string("scheme") && c.count(nb, "num_barriers")))
    return false;
  char name[32];
  for (int32_t i = 0; i < nb; ++i) {  // each name takes >= 5 bytes: a huge count fails within the buffer
    std::snprintf(name, sizeof name, "barrier_names[%d]", static_cast<int>(i));
    if (!c.string(name)) return false;
  }
  return c.array(nb, 2 * 8, "barrier_values, barrier_margins") && c.skip(8 + 4, "slack, controller_status") &&
         c.string("controller_status_text") &&
         c.skip(4 + 4 + 1 + 1 + 4 + 4 + 8 + 8 + 8 + 4 + 8 + 4, "mpc_status ... rejected_messages") &&
         c.string("last_rejection") && c.skip(4, "fail_safe_commands") &&
         c.skip(3 * 8 + 1 + 1 + 8, "reference_time_s ... stalled_for_s") && c.count(nblk, "num_blocking") &&
         c.array(nblk, 4, "blocking") && c.skip(1 + 8 + 1 + 1, "on_detour ... no_detour") &&
         c.skip(1 + 1, "uncertainty_exceeded, guarantee_covers_uncertainty") && c.skip(8, "daemon_start_utime") &&
         c.done();
}

inline bool well_formed(Cursor& c, const trajectory_t*) {
  int32_t nx = 0, n = 0;
  return c.hash(trajectory_t::getHash()) && c.skip(8 + 8 + 1, "utime, first_index, model") && c.count(nx, "nx") &&
         c.count(n, "num_samples") && c.array(n, 8, "sample_utime") && c.array2(n, nx, 8, "x") && c.done();
}

// lcm-gen's decode leaves a vector untouched when its count is 0: a reused message would keep the
// previous message's elements (an empty obstacles_t after one with 3 discs would still hold 3 and be
// refused as a size mismatch). clear() keeps the capacity, so a reused message does not reallocate.
inline void clear_arrays(state_t& m) { m.x.clear(); }
inline void clear_arrays(obstacles_t& m) {
  m.x.clear();
  m.y.clear();
  m.radius.clear();
  m.vx.clear();
  m.vy.clear();
  m.position_error.clear();
  m.radius_error.clear();
}
inline void clear_arrays(obstacle_shapes_t& m) {
  m.kind.clear();
  m.x.clear();
  m.y.clear();
  m.heading.clear();
  m.radius.clear();
  m.vx.clear();
  m.vy.clear();
  m.yaw_rate.clear();
  m.num_vertices.clear();
  m.vertex_x.clear();
  m.vertex_y.clear();
  m.position_error.clear();
  m.radius_error.clear();
}
inline void clear_arrays(command_t& m) {
  m.u_safe.clear();
  m.u_nom.clear();
  m.setpoint.clear();
}
inline void clear_arrays(diagnostics_t& m) {
  m.barrier_names.clear();
  m.barrier_values.clear();
  m.barrier_margins.clear();
  m.blocking.clear();
}
inline void clear_arrays(trajectory_t& m) {
  m.sample_utime.clear();
  m.x.clear();
}

}  // namespace wire

/// Decodes raw bytes into `msg`; false unless the bytes are exactly one well-formed message of this
/// type (fingerprint, every count >= 0 and within the bytes, strings NUL-terminated). Never throws,
/// never reads outside [data, data + size), and allocates at most what the message's own arrays
/// need. On false, `msg` may hold part of the bytes: do not use it; `why`, when given, names the
/// field that broke it.
template <class Msg>
bool decode(const void* data, int size, Msg& msg, RejectionDetail* why = nullptr) {
  if (size < 0 || (data == nullptr && size != 0)) {
    if (why != nullptr) why->set("%s: no bytes (size %d)", Msg::getTypeName(), size);
    return false;
  }
  // No bytes at all: the walk below names the fingerprint it misses; it reads none of them, but never
  // hand lcm-gen's decode a null pointer either.
  static const uint8_t kNoBytes[1] = {0};
  if (data == nullptr) data = kNoBytes;
  wire::Cursor cursor(data, size, Msg::getTypeName(), why);
  if (!wire::well_formed(cursor, &msg)) return false;
  wire::clear_arrays(msg);
  if (msg.decode(data, 0, size) == size) return true;
  if (why != nullptr) why->set("%s: lcm-gen's decode refused it", Msg::getTypeName());  // the walk rules this out
  return false;
}

/// The state_t model code of a model: ModelKind's value (0 MSTTR, 1 SSTTR).
template <class Model>
constexpr int8_t model_code() {
  return static_cast<int8_t>(ScenarioModel<Model>::kKind);
}

/// Reads a state for `Model`; x is written only when the message is accepted.
template <class Model>
Rejection read_state(const state_t& msg, typename Model::State& x, RejectionDetail* detail = nullptr) {
  RejectionDetail scratch;
  RejectionDetail& d = detail ? *detail : scratch;
  if (msg.utime < 0) return d.set("utime = %" PRId64 ": expected >= 0", msg.utime), Rejection::kTime;
  if (msg.model != model_code<Model>())
    return d.set("model = %d: expected %d (%s)", int{msg.model}, int{model_code<Model>()}, Model::kName),
           Rejection::kModel;
  if (msg.nx != Model::kNx || static_cast<int>(msg.x.size()) != Model::kNx)
    return d.set("nx = %d: expected %d (%s)", int{msg.nx}, Model::kNx, Model::kName), Rejection::kSize;
  for (int i = 0; i < Model::kNx; ++i)
    if (!std::isfinite(msg.x[i]))
      return d.set("x[%d] (%s) = %g: expected a finite number", i, Model::state_name(i), msg.x[i]),
             Rejection::kNonFinite;
  for (int i = 0; i < Model::kNx; ++i) x[i] = msg.x[i];
  return Rejection::kNone;
}

/// Obstacle j of a shapes message whose vertices start at vertex_x[first] (its counts checked).
inline Obstacle shape_of(const obstacle_shapes_t& msg, std::size_t j, std::size_t first) {
  Obstacle o{msg.x[j],       msg.y[j],        msg.radius[j],
             msg.vx[j],      msg.vy[j],       static_cast<ShapeKind>(msg.kind[j]),
             msg.heading[j], msg.yaw_rate[j], msg.num_vertices[j]};
  for (int i = 0; i < o.num_vertices; ++i)
    o.vertices[i] = {msg.vertex_x[first + static_cast<std::size_t>(i)],
                     msg.vertex_y[first + static_cast<std::size_t>(i)]};
  o.position_error = msg.position_error[j];
  o.radius_error = msg.radius_error[j];
  return o;
}

/// Obstacle j's declared errors: any number is one (a negative one means the controller's default),
/// but not a NaN or an infinity. False, with the field and the index in `d`, on the first that is not.
template <class Msg>
bool declared_errors_finite(const Msg& msg, std::size_t j, RejectionDetail& d) {
  const double v[2] = {msg.position_error[j], msg.radius_error[j]};
  const char* names[2] = {"position_error", "radius_error"};
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(v[i]))
      return d.set("%s[%d] = %g: expected a finite number (negative: the default)", names[i], static_cast<int>(j),
                   v[i]),
             false;
  return true;
}

/// Reads obstacles into out[0, count); at most `capacity` of them, each with its declared errors
/// (negative: the controller's default). The whole message is refused when any disc is not finite
/// (its declared errors included) or has radius <= 0: a perception message with a NaN is not trusted
/// in part. out and count are written only when the message is accepted.
inline Rejection read_obstacles(const obstacles_t& msg, Obstacle* out, int capacity, int& count,
                                RejectionDetail* detail = nullptr) {
  RejectionDetail scratch;
  RejectionDetail& d = detail ? *detail : scratch;
  if (msg.utime < 0) return d.set("utime = %" PRId64 ": expected >= 0", msg.utime), Rejection::kTime;
  if (msg.count < 0 || msg.count > capacity)
    return d.set("count = %d: expected 0 to %d", int{msg.count}, capacity), Rejection::kCount;
  const std::size_t n = static_cast<std::size_t>(msg.count);
  if (msg.x.size() != n || msg.y.size() != n || msg.radius.size() != n || msg.vx.size() != n || msg.vy.size() != n ||
      msg.position_error.size() != n || msg.radius_error.size() != n)
    return d.set("array lengths differ from count = %d", int{msg.count}), Rejection::kSize;
  for (std::size_t j = 0; j < n; ++j) {
    const double v[5] = {msg.x[j], msg.y[j], msg.radius[j], msg.vx[j], msg.vy[j]};
    const char* names[5] = {"x", "y", "radius", "vx", "vy"};
    for (int i = 0; i < 5; ++i)
      if (!std::isfinite(v[i]))
        return d.set("%s[%d] = %g: expected a finite number", names[i], static_cast<int>(j), v[i]),
               Rejection::kNonFinite;
    if (!declared_errors_finite(msg, j, d)) return Rejection::kNonFinite;
    if (!(msg.radius[j] > 0.0))
      return d.set("radius[%d] = %g: expected > 0", static_cast<int>(j), msg.radius[j]), Rejection::kRadius;
  }
  for (std::size_t j = 0; j < n; ++j) {
    out[j] = Obstacle{msg.x[j], msg.y[j], msg.radius[j], msg.vx[j], msg.vy[j]};
    out[j].position_error = msg.position_error[j];
    out[j].radius_error = msg.radius_error[j];
  }
  count = msg.count;
  return Rejection::kNone;
}

/// The number of core vertices an obstacle of `kind` has: [lo, hi] (disc 1, segment 2, box 4,
/// polygon 3 to kMaxShapeVertices).
constexpr void vertex_range(ShapeKind kind, int& lo, int& hi) {
  switch (kind) {
    case ShapeKind::kDisc: lo = hi = 1; return;
    case ShapeKind::kSegment: lo = hi = 2; return;
    case ShapeKind::kBox: lo = hi = 4; return;
    case ShapeKind::kPolygon: lo = 3, hi = kMaxShapeVertices; return;
  }
  lo = 1, hi = 0;
}

/// Reads obstacles of every shape into out[0, count); at most `capacity` of them (obstacles, not
/// vertices). The whole message is refused, naming the field and the obstacle, when the arrays
/// disagree with the counts (total_vertices must be the sum of num_vertices), a kind is unknown or
/// has a vertex count it cannot have, or any obstacle is not valid (Obstacle::validate's checks:
/// finite, declared errors included, radius, convex and counter-clockwise). out and count are
/// written only when the message is accepted. Allocates nothing, except for validate()'s words when
/// a shape is refused.
inline Rejection read_obstacle_shapes(const obstacle_shapes_t& msg, Obstacle* out, int capacity, int& count,
                                      RejectionDetail* detail = nullptr) {
  RejectionDetail scratch;
  RejectionDetail& d = detail ? *detail : scratch;
  if (msg.utime < 0) return d.set("utime = %" PRId64 ": expected >= 0", msg.utime), Rejection::kTime;
  if (msg.count < 0 || msg.count > capacity)
    return d.set("count = %d: expected 0 to %d", int{msg.count}, capacity), Rejection::kCount;
  const std::size_t n = static_cast<std::size_t>(msg.count);
  if (msg.kind.size() != n || msg.x.size() != n || msg.y.size() != n || msg.heading.size() != n ||
      msg.radius.size() != n || msg.vx.size() != n || msg.vy.size() != n || msg.yaw_rate.size() != n ||
      msg.num_vertices.size() != n || msg.position_error.size() != n || msg.radius_error.size() != n)
    return d.set("array lengths differ from count = %d", int{msg.count}), Rejection::kSize;
  const std::size_t nv = msg.total_vertices < 0 ? 0 : static_cast<std::size_t>(msg.total_vertices);
  if (msg.total_vertices < 0 || msg.vertex_x.size() != nv || msg.vertex_y.size() != nv)
    return d.set("vertex_x, vertex_y lengths differ from total_vertices = %d", int{msg.total_vertices}),
           Rejection::kSize;
  int64_t sum = 0;
  for (std::size_t j = 0; j < n; ++j) {
    // int8_t in the message, signed on purpose: a negative kind or count is refused like any other.
    const int k = msg.kind[j];  // NOLINT(bugprone-signed-char-misuse)
    if (k < static_cast<int>(ShapeKind::kDisc) || k > static_cast<int>(ShapeKind::kSegment))
      return d.set("kind[%d] = %d: expected 0 (disc), 1 (box), 2 (polygon) or 3 (segment)", static_cast<int>(j), k),
             Rejection::kKind;
    int lo = 0, hi = 0;
    vertex_range(static_cast<ShapeKind>(k), lo, hi);
    const int v = msg.num_vertices[j];  // NOLINT(bugprone-signed-char-misuse)
    if (v < lo || v > hi) {
      const char* kind = to_string(static_cast<ShapeKind>(k));
      if (lo == hi)
        return d.set("num_vertices[%d] = %d: a %s has %d", static_cast<int>(j), v, kind, lo), Rejection::kVertices;
      return d.set("num_vertices[%d] = %d: a %s has %d to %d", static_cast<int>(j), v, kind, lo, hi),
             Rejection::kVertices;
    }
    sum += v;
  }
  if (sum != msg.total_vertices)
    return d.set("total_vertices = %d: expected the sum of num_vertices, %lld", int{msg.total_vertices},
                 static_cast<long long>(sum)),
           Rejection::kSize;
  for (std::size_t j = 0, first = 0; j < n; first += static_cast<std::size_t>(msg.num_vertices[j]), ++j) {
    const double v[7] = {msg.x[j], msg.y[j], msg.heading[j], msg.radius[j], msg.vx[j], msg.vy[j], msg.yaw_rate[j]};
    const char* names[7] = {"x", "y", "heading", "radius", "vx", "vy", "yaw_rate"};
    for (int i = 0; i < 7; ++i)
      if (!std::isfinite(v[i]))
        return d.set("%s[%d] = %g: expected a finite number", names[i], static_cast<int>(j), v[i]),
               Rejection::kNonFinite;
    if (!declared_errors_finite(msg, j, d)) return Rejection::kNonFinite;
    for (std::size_t i = first; i < first + static_cast<std::size_t>(msg.num_vertices[j]); ++i)
      if (!std::isfinite(msg.vertex_x[i]) || !std::isfinite(msg.vertex_y[i]))
        return d.set("vertex_x[%d], vertex_y[%d] = %g, %g (obstacle %d): expected finite numbers", static_cast<int>(i),
                     static_cast<int>(i), msg.vertex_x[i], msg.vertex_y[i], static_cast<int>(j)),
               Rejection::kNonFinite;
  }
  // Checked on the stack, so that a refused message leaves out untouched; only a refusal asks
  // validate() for its words (it allocates them).
  for (std::size_t j = 0, first = 0; j < n; first += static_cast<std::size_t>(msg.num_vertices[j]), ++j) {
    const Obstacle o = shape_of(msg, j, first);
    if (o.is_valid()) continue;
    try {
      o.validate("obstacles[" + std::to_string(j) + "]");
      d.set("obstacles[%d]: not a valid shape", static_cast<int>(j));
    } catch (const std::exception& e) {
      d.set("%s", e.what());
    }
    return Rejection::kShape;
  }
  for (std::size_t j = 0, first = 0; j < n; first += static_cast<std::size_t>(msg.num_vertices[j]), ++j)
    out[j] = shape_of(msg, j, first);
  count = msg.count;
  return Rejection::kNone;
}

/// Reads a command's applied input for `Model` (the plant's side).
template <class Model>
Rejection read_command(const command_t& msg, typename Model::Input& u, RejectionDetail* detail = nullptr) {
  RejectionDetail scratch;
  RejectionDetail& d = detail ? *detail : scratch;
  if (msg.nu != Model::kNu || static_cast<int>(msg.u_safe.size()) != Model::kNu ||
      static_cast<int>(msg.u_nom.size()) != Model::kNu)
    return d.set("nu = %d: expected %d (%s)", int{msg.nu}, Model::kNu, Model::kName), Rejection::kSize;
  for (int i = 0; i < Model::kNu; ++i)
    if (!std::isfinite(msg.u_safe[i]))
      return d.set("u_safe[%d] = %g: expected a finite number", i, msg.u_safe[i]), Rejection::kNonFinite;
  for (int i = 0; i < Model::kNu; ++i) u[i] = msg.u_safe[i];
  return Rejection::kNone;
}

/// The command as the vehicle's guard takes it (command_guard.hpp): read_command's checks, then the
/// stop: a manoeuvre the receiver knows, a period, and a validity >= 0 (0: lapsed on arrival).
template <class Model>
Rejection read_guarded_command(const command_t& msg, GuardedCommand<Model>& c, RejectionDetail* detail = nullptr) {
  RejectionDetail scratch;
  RejectionDetail& d = detail ? *detail : scratch;
  const Rejection why = read_command<Model>(msg, c.u, &d);
  if (why != Rejection::kNone) return why;
  if (msg.stop_manoeuvre < 0 || msg.stop_manoeuvre >= kNumBackupManoeuvres)
    return d.set("stop_manoeuvre = %d: expected 0 (hold steering) or 1 (straighten)", int{msg.stop_manoeuvre}),
           Rejection::kKind;
  if (!(msg.period_s > 0.0 && msg.period_s < 1e3))
    return d.set("period_s = %g: expected a period in (0, 1000) s", msg.period_s), Rejection::kNonFinite;
  if (msg.valid_until_utime < 0)
    return d.set("valid_until_utime = %" PRId64 ": expected a time >= 0", msg.valid_until_utime), Rejection::kTime;
  c.stop = static_cast<BackupManoeuvre>(msg.stop_manoeuvre);
  c.period = msg.period_s;
  c.valid_until = msg.valid_until_utime;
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
  msg.position_error.resize(count);
  msg.radius_error.resize(count);
  for (int j = 0; j < count; ++j) {
    msg.x[j] = obstacles[j].x;
    msg.y[j] = obstacles[j].y;
    msg.radius[j] = obstacles[j].radius;
    msg.vx[j] = obstacles[j].vx;
    msg.vy[j] = obstacles[j].vy;
    msg.position_error[j] = obstacles[j].position_error;
    msg.radius_error[j] = obstacles[j].radius_error;
  }
}

/// Obstacles of any shape at time utime (poses as given: the caller advances them).
inline void write_obstacle_shapes(int64_t utime, const Obstacle* obstacles, int count, obstacle_shapes_t& msg) {
  msg.utime = utime;
  msg.count = count;
  const std::size_t n = static_cast<std::size_t>(count);
  msg.kind.resize(n);
  msg.x.resize(n);
  msg.y.resize(n);
  msg.heading.resize(n);
  msg.radius.resize(n);
  msg.vx.resize(n);
  msg.vy.resize(n);
  msg.yaw_rate.resize(n);
  msg.num_vertices.resize(n);
  msg.position_error.resize(n);
  msg.radius_error.resize(n);
  int total = 0;
  for (int j = 0; j < count; ++j) total += obstacles[j].num_vertices;
  msg.total_vertices = total;
  msg.vertex_x.resize(static_cast<std::size_t>(total));
  msg.vertex_y.resize(static_cast<std::size_t>(total));
  std::size_t v = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const Obstacle& o = obstacles[j];
    msg.kind[j] = static_cast<int8_t>(o.kind);
    msg.x[j] = o.x;
    msg.y[j] = o.y;
    msg.heading[j] = o.heading;
    msg.radius[j] = o.radius;
    msg.vx[j] = o.vx;
    msg.vy[j] = o.vy;
    msg.yaw_rate[j] = o.yaw_rate;
    msg.num_vertices[j] = static_cast<int8_t>(o.num_vertices);
    msg.position_error[j] = o.position_error;
    msg.radius_error[j] = o.radius_error;
    for (int i = 0; i < o.num_vertices; ++i, ++v) {
      msg.vertex_x[v] = o.vertices[i].x;
      msg.vertex_y[v] = o.vertices[i].y;
    }
  }
}

/// `valid_until_utime`: until when the vehicle may apply u_safe (0: lapsed on arrival).
template <class Model>
void write_command(const Command<Model>& c, int64_t utime, int64_t state_seq, int64_t state_utime,
                   int64_t valid_until_utime, command_t& msg) {
  msg.utime = utime;
  msg.state_seq = state_seq;
  msg.state_utime = state_utime;
  msg.nu = Model::kNu;
  msg.u_safe.resize(Model::kNu);
  msg.u_nom.resize(Model::kNu);
  msg.setpoint.resize(Model::kNu);
  for (int i = 0; i < Model::kNu; ++i) {
    msg.u_safe[i] = c.u_safe[i];
    msg.u_nom[i] = c.u_nom[i];
    msg.setpoint[i] = c.setpoint[i];
  }
  msg.setpoint_valid = c.setpoint_valid ? 1 : 0;
  msg.period_s = c.period;
  msg.status = static_cast<int32_t>(c.status);
  msg.status_text = to_string(c.status);
  msg.valid_until_utime = valid_until_utime;
  msg.stop_manoeuvre = static_cast<int8_t>(c.stop);
  msg.stop_verified = c.guarantee_holds ? 1 : 0;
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
    msg.reference_time_s = c.reference_time;
    msg.progress_m = c.progress;
    msg.path_distance_m = c.path_distance;
    msg.finished = c.finished ? 1 : 0;
    msg.blocked = c.blocked ? 1 : 0;
    msg.stalled_for_s = c.stalled_for;
    // Blocking barriers as indices into this message's barrier_names (no strings: no allocation).
    msg.blocking.resize(kMaxBlockingBarriers);
    int n = 0;
    for (int k = 0; k < c.num_blocking; ++k)
      for (int i = 0; i < nb; ++i)
        if (equal(r.barriers[i].id, c.blocking[k])) {
          msg.blocking[n++] = i;
          break;
        }
    msg.blocking.resize(n);
    msg.num_blocking = n;
    msg.on_detour = c.on_detour ? 1 : 0;
    msg.detour_offset_m = c.detour_offset;
    msg.path_obstructed = c.path_obstructed ? 1 : 0;
    msg.no_detour = c.no_detour ? 1 : 0;
    msg.uncertainty_exceeded = c.uncertainty_exceeded ? 1 : 0;
    msg.guarantee_covers_uncertainty = c.guarantee_covers_uncertainty ? 1 : 0;
  }

 private:
  static bool equal(const BarrierId& a, const BarrierId& b) {
    return a.kind == b.kind && a.spec == b.spec && a.obstacle == b.obstacle && a.upper == b.upper;
  }
  std::vector<BarrierId> ids_;
};

}  // namespace mcbf::lcm_io
