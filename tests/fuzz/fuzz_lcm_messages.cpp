// libFuzzer harness of the LCM message decoding of the apps (cpp/include/mcbf/lcm/wire.hpp): the input is the
// payload of one LCM message (fingerprint first), exactly as a subscriber receives it; it is decoded
// as each of the six types (the fingerprint makes at most one of them accept it). The contract:
//  - lcm_io::decode never throws, never reads outside the buffer, and allocates no more than the
//    message's size implies (counted here: at most 8 bytes per byte of message, plus a little);
//  - decoding into a message that held a previous one gives the same result as into a fresh one
//    (the daemons reuse their messages);
//  - an accepted message re-encodes to exactly the input bytes;
//  - read_state / read_obstacles / read_obstacle_shapes / read_command either refuse it with a reason
//    or return values that are finite (and radii > 0, counts within the capacity, every shape valid).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mcbf/lcm/wire.hpp"
#include "mcbf/trajectory_t.hpp"

namespace {

using namespace mcbf;
namespace io = mcbf::lcm_io;

// Bytes allocated through operator new while `counting` (the decode calls below).
bool counting = false;
size_t allocated = 0;

[[noreturn]] void bug(const char* type, const char* what) {
  std::fprintf(stderr, "fuzz_lcm_messages: %s: %s\n", type, what);
  std::abort();
}

// A previous message of each type, as a daemon's reused message would hold it: non-empty arrays and
// strings, so that stale contents would show.
state_t previous_state() {
  state_t m;
  m.utime = 1;
  m.seq = 2;
  m.model = 0;
  m.nx = 8;
  m.x.assign(8, 1.0);
  return m;
}
obstacles_t previous_obstacles() {
  obstacles_t m;
  m.utime = 1;
  m.count = 3;
  m.x = m.y = m.vx = m.vy = {1.0, 2.0, 3.0};
  m.radius = {1.0, 1.0, 1.0};
  m.position_error = m.radius_error = {0.5, -1.0, 0.25};
  return m;
}
obstacle_shapes_t previous_shapes() {
  const Obstacle scene[2] = {Obstacle::box(1, 2, 0.3, 4, 2), Obstacle::segment(0, 0, 5, 0, 0.2)};
  obstacle_shapes_t m;
  io::write_obstacle_shapes(1, scene, 2, m);
  return m;
}
command_t previous_command() {
  command_t m;
  m.utime = m.state_seq = m.state_utime = 1;
  m.nu = 3;
  m.u_safe = m.u_nom = m.setpoint = {0.1, 0.2, 0.3};
  m.status = 0;
  m.status_text = "ok";
  m.period_s = 0.2;
  m.valid_until_utime = 200001;
  m.stop_manoeuvre = 1;
  m.stop_verified = 1;
  return m;
}
diagnostics_t previous_diagnostics() {
  diagnostics_t m{};
  m.scenario = "turn90";
  m.model = "msttr";
  m.scheme = "multi-cbf";
  m.num_barriers = 2;
  m.barrier_names = {"tractor[0]:obstacle[0]", "psi_max:upper"};
  m.barrier_values = m.barrier_margins = {1.0, 2.0};
  m.controller_status_text = "ok";
  m.last_rejection = "state: size_mismatch";
  return m;
}
trajectory_t previous_trajectory() {
  trajectory_t m{};
  m.model = 0;
  m.nx = 8;
  m.num_samples = 2;
  m.sample_utime = {1, 2};
  m.x.assign(2, std::vector<double>(8, 1.0));
  return m;
}

template <class Msg>
std::vector<uint8_t> encoded(const Msg& m) {
  std::vector<uint8_t> out(static_cast<size_t>(m.getEncodedSize()));
  if (m.encode(out.data(), 0, static_cast<int>(out.size())) != static_cast<int>(out.size()))
    bug(Msg::getTypeName(), "encode of a decoded message failed");
  return out;
}

/// Decodes into a fresh and into a reused message; returns whether it was accepted.
template <class Msg>
bool decode_both(const uint8_t* data, size_t size, const Msg& previous, Msg& fresh, Msg& reused) {
  reused = previous;
  counting = true;
  allocated = 0;
  const bool a = io::decode(data, static_cast<int>(size), fresh);
  const size_t allocated_fresh = allocated;
  io::RejectionDetail why;  // the reason is written without allocating, and always says something
  const bool b = io::decode(data, static_cast<int>(size), reused, &why);
  counting = false;
  if (!b && (why.text[0] == 0 || std::memchr(why.text, 0, sizeof why.text) == nullptr))
    bug(Msg::getTypeName(), "a refused message got no reason, or an unterminated one");
  if (allocated_fresh > 8 * size + 4096)
    bug(Msg::getTypeName(),
        ("decode allocated " + std::to_string(allocated_fresh) + " bytes for a message of " + std::to_string(size))
            .c_str());
  if (a != b) bug(Msg::getTypeName(), "decode into a reused message disagrees with a fresh one");
  if (!a) return false;
  const std::vector<uint8_t> e = encoded(fresh);
  if (e.size() != size || std::memcmp(e.data(), data, size) != 0)
    bug(Msg::getTypeName(), "an accepted message does not re-encode to the same bytes");
  if (encoded(reused) != e) bug(Msg::getTypeName(), "the reused message decoded to something else");
  return true;
}

template <class Model>
io::Rejection check_state(const state_t& m) {
  typename Model::State x = Model::State::Constant(NAN);
  const io::Rejection why = io::read_state<Model>(m, x);
  if (why == io::Rejection::kNone && !x.allFinite()) bug("state_t", "read_state accepted a non-finite state");
  return why;
}

template <class Model>
io::Rejection check_command(const command_t& m) {
  typename Model::Input u = Model::Input::Constant(NAN);
  const io::Rejection why = io::read_command<Model>(m, u);
  if (why == io::Rejection::kNone && !u.allFinite()) bug("command_t", "read_command accepted a non-finite input");
  GuardedCommand<Model> c;
  c.u = Model::Input::Constant(NAN);
  const io::Rejection guarded = io::read_guarded_command<Model>(m, c);
  if (guarded == io::Rejection::kNone && (!c.u.allFinite() || !(c.period > 0.0) || static_cast<int>(c.stop) < 0 ||
                                          static_cast<int>(c.stop) >= kNumBackupManoeuvres || c.valid_until < 0))
    bug("command_t", "read_guarded_command accepted a command the guard cannot apply");
  if (why != io::Rejection::kNone && guarded == io::Rejection::kNone)
    bug("command_t", "read_guarded_command accepted what read_command refused");
  return why;
}

io::Rejection check_obstacles(const obstacles_t& m, int capacity) {
  std::vector<Obstacle> out(static_cast<size_t>(capacity));
  int count = -1;
  const io::Rejection why = io::read_obstacles(m, out.data(), capacity, count);
  if (why != io::Rejection::kNone) return why;
  if (count < 0 || count > capacity) bug("obstacles_t", "read_obstacles returned a count outside [0, capacity]");
  for (int j = 0; j < count; ++j) {
    const Obstacle& o = out[j];
    if (!(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.vx) && std::isfinite(o.vy) &&
          std::isfinite(o.radius) && o.radius > 0.0 && std::isfinite(o.position_error) &&
          std::isfinite(o.radius_error)))
      bug("obstacles_t", "read_obstacles accepted a non-finite disc or a radius <= 0");
  }
  return why;
}

io::Rejection check_shapes(const obstacle_shapes_t& m, int capacity) {
  std::vector<Obstacle> out(static_cast<size_t>(capacity));
  int count = -1;
  const io::Rejection why = io::read_obstacle_shapes(m, out.data(), capacity, count);
  if (why != io::Rejection::kNone) return why;
  if (count < 0 || count > capacity)
    bug("obstacle_shapes_t", "read_obstacle_shapes returned a count outside [0, capacity]");
  for (int j = 0; j < count; ++j)
    if (!out[j].is_valid()) bug("obstacle_shapes_t", "read_obstacle_shapes accepted an invalid shape");
  return why;
}

}  // namespace

// Counts what decode allocates: the sanitizer's malloc hook sees every allocation (new included).
extern "C" void __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*, size_t),
                                                          void (*)(const volatile void*));
namespace {
void on_malloc(const volatile void*, size_t n) {
  if (counting) allocated += n;
}
void on_free(const volatile void*) {}
const bool hooks_installed = (__sanitizer_install_malloc_and_free_hooks(on_malloc, on_free), true);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 24)) return 0;  // decode takes an int size
  static const state_t ps = previous_state();
  static const obstacles_t po = previous_obstacles();
  static const obstacle_shapes_t pshapes = previous_shapes();
  static const command_t pc = previous_command();
  static const diagnostics_t pd = previous_diagnostics();
  static const trajectory_t pt = previous_trajectory();
  int accepted = 0;
  {
    state_t a, b;
    if (decode_both(data, size, ps, a, b)) {
      ++accepted;
      if (check_state<Msttr>(a) != check_state<Msttr>(b) || check_state<Ssttr>(a) != check_state<Ssttr>(b))
        bug("state_t", "read_state of a reused message differs from a fresh one");
    }
  }
  {
    obstacles_t a, b;
    if (decode_both(data, size, po, a, b)) {
      ++accepted;
      if (check_obstacles(a, 4) != check_obstacles(b, 4) || check_obstacles(a, 32) != check_obstacles(b, 32))
        bug("obstacles_t", "read_obstacles of a reused message differs from a fresh one");
    }
  }
  {
    obstacle_shapes_t a, b;
    if (decode_both(data, size, pshapes, a, b)) {
      ++accepted;
      if (check_shapes(a, 4) != check_shapes(b, 4) || check_shapes(a, 32) != check_shapes(b, 32))
        bug("obstacle_shapes_t", "read_obstacle_shapes of a reused message differs from a fresh one");
    }
  }
  {
    command_t a, b;
    if (decode_both(data, size, pc, a, b)) {
      ++accepted;
      if (check_command<Msttr>(a) != check_command<Msttr>(b) || check_command<Ssttr>(a) != check_command<Ssttr>(b))
        bug("command_t", "read_command of a reused message differs from a fresh one");
    }
  }
  {
    diagnostics_t a, b;
    accepted += decode_both(data, size, pd, a, b);
  }
  {
    trajectory_t a, b;
    accepted += decode_both(data, size, pt, a, b);
  }
  if (accepted > 1) bug("message", "accepted as more than one type");
  return 0;
}
