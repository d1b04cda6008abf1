// The LCM message types over memq:// (encode → publish → receive → decode, field by field), and the
// validated conversions of cpp/include/mcbf/lcm/wire.hpp: every rejection reason, and write → read identity.

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "mcbf/lcm/wire.hpp"
#include "mcbf/trajectory_t.hpp"

namespace {

using namespace mcbf;
namespace io = mcbf::lcm_io;

/// Publishes `msg` on memq:// and returns what a raw subscriber decoded.
template <class Msg>
Msg round_trip(const Msg& msg, const std::string& channel = "TEST") {
  lcm::LCM lcm("memq://");
  EXPECT_TRUE(lcm.good());
  struct Sink {
    std::vector<uint8_t> bytes;
    int count = 0;
    void on(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      const auto* p = static_cast<const uint8_t*>(rbuf->data);
      bytes.assign(p, p + rbuf->data_size);
      ++count;
    }
  } sink;
  lcm::Subscription* sub = lcm.subscribe(channel, &Sink::on, &sink);
  EXPECT_EQ(lcm.publish(channel, &msg), 0);
  EXPECT_GT(lcm.handleTimeout(1000), 0);
  lcm.unsubscribe(sub);
  EXPECT_EQ(sink.count, 1);
  Msg out;
  EXPECT_TRUE(io::decode(sink.bytes.data(), static_cast<int>(sink.bytes.size()), out));
  return out;
}

std::mt19937_64 rng(7);
double rnd() { return std::uniform_real_distribution<double>(-1e3, 1e3)(rng); }

TEST(LcmMessages, StateRoundTrip) {
  state_t m;
  m.utime = 1234567890123;
  m.seq = 42;
  m.model = 1;
  m.nx = 5;
  for (int i = 0; i < 5; ++i) m.x.push_back(rnd());
  const state_t r = round_trip(m);
  EXPECT_EQ(r.utime, m.utime);
  EXPECT_EQ(r.seq, m.seq);
  EXPECT_EQ(r.model, m.model);
  ASSERT_EQ(r.nx, 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.x[i], m.x[i]);  // bit-exact: doubles travel unchanged
}

TEST(LcmMessages, ObstaclesRoundTrip) {
  obstacles_t m;
  m.utime = 99;
  m.count = 3;
  for (int j = 0; j < 3; ++j) {
    m.x.push_back(rnd());
    m.y.push_back(rnd());
    m.radius.push_back(std::abs(rnd()) + 0.1);
    m.vx.push_back(rnd());
    m.vy.push_back(rnd());
    m.position_error.push_back(rnd());  // either sign: negative is the controller's default
    m.radius_error.push_back(rnd());
  }
  const obstacles_t r = round_trip(m);
  EXPECT_EQ(r.utime, 99);
  ASSERT_EQ(r.count, 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(r.x[j], m.x[j]);
    EXPECT_EQ(r.y[j], m.y[j]);
    EXPECT_EQ(r.radius[j], m.radius[j]);
    EXPECT_EQ(r.vx[j], m.vx[j]);
    EXPECT_EQ(r.vy[j], m.vy[j]);
    EXPECT_EQ(r.position_error[j], m.position_error[j]);
    EXPECT_EQ(r.radius_error[j], m.radius_error[j]);
  }
  obstacles_t empty;
  empty.utime = 5;
  empty.count = 0;
  EXPECT_EQ(round_trip(empty).count, 0);
}

TEST(LcmMessages, CommandRoundTrip) {
  command_t m;
  m.utime = 7;
  m.state_seq = -1;
  m.state_utime = -1;
  m.nu = 3;
  m.u_safe = {rnd(), rnd(), rnd()};
  m.u_nom = {rnd(), rnd(), rnd()};
  m.setpoint = {rnd(), rnd(), rnd()};
  m.setpoint_valid = 1;
  m.period_s = 0.05;
  m.status = static_cast<int>(ControllerStatus::kStaleState);
  m.status_text = to_string(ControllerStatus::kStaleState);
  const command_t r = round_trip(m);
  EXPECT_EQ(r.utime, 7);
  EXPECT_EQ(r.state_seq, -1);
  EXPECT_EQ(r.state_utime, -1);
  ASSERT_EQ(r.nu, 3);
  EXPECT_EQ(r.u_safe, m.u_safe);
  EXPECT_EQ(r.u_nom, m.u_nom);
  EXPECT_EQ(r.setpoint, m.setpoint);
  EXPECT_EQ(r.setpoint_valid, 1);
  EXPECT_EQ(r.period_s, 0.05);
  EXPECT_EQ(r.status, m.status);
  EXPECT_EQ(r.status_text, "stale_state");
}

TEST(LcmMessages, DiagnosticsRoundTrip) {
  diagnostics_t m{};  // value-initialised: lcm-gen's types leave the fields not set below undefined
  m.utime = 11;
  m.state_seq = 3;
  m.state_utime = 600000;
  m.scenario = "turn90";
  m.model = "msttr";
  m.scheme = "multi-cbf";
  m.num_barriers = 2;
  m.barrier_names = {"tractor[0]:obstacle[0]", "psi_max:upper"};
  m.barrier_values = {rnd(), rnd()};
  m.barrier_margins = {rnd(), rnd()};
  m.slack = 0.25;
  m.controller_status = 2;
  m.controller_status_text = "relaxed";
  m.mpc_status = 1;
  m.filter_status = 1;
  m.mpc_ran = 1;
  m.guarantee_holds = 0;
  m.mpc_iterations = 17;
  m.filter_iterations = 4;
  m.mpc_time_us = 31.5;
  m.filter_time_us = 2.25;
  m.step_time_us = 40.0;
  m.num_obstacles = 2;
  m.obstacle_age_s = 0.0;
  m.rejected_messages = 5;
  m.last_rejection = "obstacles: non_finite";
  m.fail_safe_commands = 9;
  m.uncertainty_exceeded = 1;
  m.guarantee_covers_uncertainty = 0;
  const diagnostics_t r = round_trip(m);
  EXPECT_EQ(r.uncertainty_exceeded, 1);
  EXPECT_EQ(r.guarantee_covers_uncertainty, 0);
  EXPECT_EQ(r.state_seq, 3);
  EXPECT_EQ(r.state_utime, 600000);
  EXPECT_EQ(r.scenario, "turn90");
  EXPECT_EQ(r.scheme, "multi-cbf");
  EXPECT_EQ(r.barrier_names, m.barrier_names);
  EXPECT_EQ(r.barrier_values, m.barrier_values);
  EXPECT_EQ(r.barrier_margins, m.barrier_margins);
  EXPECT_EQ(r.slack, 0.25);
  EXPECT_EQ(r.controller_status_text, "relaxed");
  EXPECT_EQ(r.mpc_iterations, 17);
  EXPECT_EQ(r.filter_iterations, 4);
  EXPECT_EQ(r.step_time_us, 40.0);
  EXPECT_EQ(r.rejected_messages, 5);
  EXPECT_EQ(r.last_rejection, m.last_rejection);
  EXPECT_EQ(r.fail_safe_commands, 9);
}

TEST(LcmMessages, DecodeRefusesOtherTypesAndTruncation) {
  state_t s;
  io::write_state<Msttr>(1, 2, Msttr::State::Constant(0.5), s);
  std::vector<uint8_t> bytes(s.getEncodedSize());
  s.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  command_t c;
  EXPECT_FALSE(io::decode(bytes.data(), static_cast<int>(bytes.size()), c));  // fingerprint differs
  state_t back;
  EXPECT_FALSE(io::decode(bytes.data(), static_cast<int>(bytes.size()) - 1, back));  // truncated
  EXPECT_FALSE(io::decode(nullptr, 0, back));
  EXPECT_TRUE(io::decode(bytes.data(), static_cast<int>(bytes.size()), back));
}

TEST(LcmIo, StateWriteReadIdentityAndRejections) {
  Msttr::State x;
  for (int i = 0; i < Msttr::kNx; ++i) x[i] = rnd();
  state_t m;
  io::write_state<Msttr>(100, 1, x, m);
  Msttr::State y = Msttr::State::Zero();
  ASSERT_EQ(io::read_state<Msttr>(m, y), io::Rejection::kNone);
  EXPECT_EQ(y, x);
  Ssttr::State z;
  EXPECT_EQ(io::read_state<Ssttr>(m, z), io::Rejection::kModel);  // an MSTTR state to an SSTTR controller

  state_t bad = m;
  bad.nx = 5;
  bad.x.resize(5);
  EXPECT_EQ(io::read_state<Msttr>(bad, y), io::Rejection::kSize);
  bad = m;
  bad.x[3] = std::numeric_limits<double>::quiet_NaN();
  const Msttr::State before = y;
  EXPECT_EQ(io::read_state<Msttr>(bad, y), io::Rejection::kNonFinite);
  EXPECT_EQ(y, before);  // untouched on rejection
  bad = m;
  bad.x[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(io::read_state<Msttr>(bad, y), io::Rejection::kNonFinite);
  bad = m;
  bad.utime = -5;
  EXPECT_EQ(io::read_state<Msttr>(bad, y), io::Rejection::kTime);
}

TEST(LcmIo, ObstaclesRejections) {
  const Obstacle in[2] = {{1, 2, 0.5, 0.1, -0.2}, {-3, 4, 1.5, 0, 0}};
  obstacles_t m;
  io::write_obstacles(10, in, 2, m);
  Obstacle out[4];
  int n = -1;
  ASSERT_EQ(io::read_obstacles(m, out, 4, n), io::Rejection::kNone);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(out[1].radius, 1.5);
  EXPECT_EQ(out[0].vy, -0.2);
  EXPECT_EQ(out[0].position_error, -1.0);  // none declared: the default travels as it is
  EXPECT_EQ(out[0].radius_error, -1.0);

  EXPECT_EQ(io::read_obstacles(m, out, 1, n), io::Rejection::kCount);  // more than the buffer
  obstacles_t bad = m;
  bad.count = -1;
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kCount);
  bad = m;
  bad.y[1] = std::numeric_limits<double>::quiet_NaN();
  n = 77;
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kNonFinite);
  EXPECT_EQ(n, 77);
  bad = m;
  bad.vx[0] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kNonFinite);
  bad = m;
  bad.radius[0] = 0.0;
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kRadius);
  bad = m;
  bad.radius[1] = -1.0;
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kRadius);
  bad = m;
  bad.x.pop_back();  // an array shorter than its count (hand-built message)
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kSize);
  bad = m;
  bad.radius_error.pop_back();
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n), io::Rejection::kSize);
}

TEST(LcmIo, ObstaclesCarryTheirDeclaredErrors) {
  // A surveyed post (2 cm, 0), one undeclared (-1: the default) and one declared by a sender that
  // writes any negative number for "the default" (-0.5, -3).
  Obstacle in[3] = {{1, 2, 0.5, 0.1, -0.2}, {-3, 4, 1.5, 0, 0}, {6, 7, 1, 0, 0}};
  in[0].position_error = 0.02, in[0].radius_error = 0.0;
  in[2].position_error = -0.5, in[2].radius_error = -3.0;
  obstacles_t m;
  io::write_obstacles(10, in, 3, m);
  const std::vector<double> position = {0.02, -1.0, -0.5}, radius = {0.0, -1.0, -3.0};
  EXPECT_EQ(m.position_error, position);
  EXPECT_EQ(m.radius_error, radius);
  const obstacles_t r = round_trip(m);
  Obstacle out[4];
  int n = -1;
  ASSERT_EQ(io::read_obstacles(r, out, 4, n), io::Rejection::kNone);
  ASSERT_EQ(n, 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(out[j].position_error, position[j]) << j;
    EXPECT_EQ(out[j].radius_error, radius[j]) << j;
  }

  io::RejectionDetail why;
  obstacles_t bad = m;
  bad.position_error[1] = std::numeric_limits<double>::quiet_NaN();
  n = 77;
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n, &why), io::Rejection::kNonFinite);
  EXPECT_STREQ(why.text, "position_error[1] = nan: expected a finite number (negative: the default)");
  EXPECT_EQ(n, 77);
  bad = m;
  bad.radius_error[2] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(io::read_obstacles(bad, out, 4, n, &why), io::Rejection::kNonFinite);
  EXPECT_STREQ(why.text, "radius_error[2] = -inf: expected a finite number (negative: the default)");
}

TEST(LcmIo, CommandWriteRead) {
  Command<Ssttr> c;
  c.u_safe << 0.5, -0.1;
  c.u_nom << 1.0, 0.2;
  c.status = ControllerStatus::kRelaxed;
  command_t m;
  io::write_command(c, 5, 3, 600000, 820000, m);
  EXPECT_EQ(m.status_text, "relaxed");
  Ssttr::Input u;
  ASSERT_EQ(io::read_command<Ssttr>(m, u), io::Rejection::kNone);
  EXPECT_EQ(u, c.u_safe);
  Msttr::Input v;
  EXPECT_EQ(io::read_command<Msttr>(m, v), io::Rejection::kSize);
  m.u_safe[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(io::read_command<Ssttr>(m, u), io::Rejection::kNonFinite);
}

// What the vehicle's guard reads: the input, until when, and the stop that follows it.
TEST(LcmIo, GuardedCommandCarriesItsValidityAndStop) {
  Command<Msttr> c;
  c.u_safe << 0.5, -0.1, 0.02;
  c.period = 0.2;
  c.stop = BackupManoeuvre::kStraighten;
  c.guarantee_holds = true;
  command_t m;
  io::write_command(c, 5, 3, 600000, 820000, m);
  EXPECT_EQ(m.valid_until_utime, 820000);
  EXPECT_EQ(m.stop_verified, 1);
  GuardedCommand<Msttr> g;
  io::RejectionDetail why;
  ASSERT_EQ(io::read_guarded_command<Msttr>(m, g, &why), io::Rejection::kNone) << why.text;
  EXPECT_EQ(g.u, c.u_safe);
  EXPECT_EQ(g.valid_until, 820000);
  EXPECT_EQ(g.stop, BackupManoeuvre::kStraighten);
  EXPECT_EQ(g.period, 0.2);
  // A watchdog command (no state it could vouch for): lapsed on arrival.
  io::write_command(c, 5, -1, -1, 0, m);
  ASSERT_EQ(io::read_guarded_command<Msttr>(m, g), io::Rejection::kNone);
  EXPECT_EQ(g.valid_until, 0);
  command_t bad = m;
  bad.stop_manoeuvre = 2;
  EXPECT_EQ(io::read_guarded_command<Msttr>(bad, g, &why), io::Rejection::kKind);
  EXPECT_STREQ(why.text, "stop_manoeuvre = 2: expected 0 (hold steering) or 1 (straighten)");
  bad = m;
  bad.period_s = 0.0;
  EXPECT_EQ(io::read_guarded_command<Msttr>(bad, g, &why), io::Rejection::kNonFinite);
  bad = m;
  bad.valid_until_utime = -5;
  EXPECT_EQ(io::read_guarded_command<Msttr>(bad, g, &why), io::Rejection::kTime);
  bad = m;
  bad.u_safe[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(io::read_guarded_command<Msttr>(bad, g, &why), io::Rejection::kNonFinite);
}

// ---- malformed payloads (found by tests/fuzz/fuzz_lcm_messages.cpp) ----
// lcm-gen's decode resizes each vector to the count it reads before checking the buffer: a negative
// count threw std::length_error out of the receive callback, 2^31 - 1 asked for 16 GB, and a count
// >= 2^28 wrapped its `int total = 8 * count` size check and read past the buffer. A string length
// <= 0 threw std::length_error. A count of 0 left a reused message's old elements in place.

template <class Msg>
std::vector<uint8_t> bytes_of(const Msg& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

void put_i32(std::vector<uint8_t>& b, size_t at, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  b[at] = static_cast<uint8_t>(u >> 24);
  b[at + 1] = static_cast<uint8_t>(u >> 16);
  b[at + 2] = static_cast<uint8_t>(u >> 8);
  b[at + 3] = static_cast<uint8_t>(u);
}

/// An SSTTR trajectory_t with one sample: hash 8, utime 8, first_index 8, model 1, nx at byte 25,
/// num_samples at 29, sample_utime at 33, x at 41; 81 bytes.
trajectory_t one_sample_trajectory() {
  trajectory_t t{};
  t.model = 1;
  t.nx = 5;
  t.num_samples = 1;
  t.sample_utime = {1};
  t.x = {std::vector<double>(5, 0.0)};
  return t;
}

/// decode must return false without throwing.
template <class Msg>
void expect_refused(const std::vector<uint8_t>& b, const char* what) {
  Msg m;
  bool ok = true;
  EXPECT_NO_THROW(ok = io::decode(b.data(), static_cast<int>(b.size()), m)) << what;
  EXPECT_FALSE(ok) << what;
}

TEST(LcmMessages, DecodeRefusesLyingCounts) {
  const Obstacle in[1] = {{1, 2, 0.5, 0.1, -0.2}};
  obstacles_t o;
  io::write_obstacles(10, in, 1, o);
  const std::vector<uint8_t> good = bytes_of(o);  // hash 8, utime 8, count 4 at byte 16, 7 doubles
  for (const int32_t count : {-1, std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max(),
                              0x20000001 /* 8 * count wraps to 8 */, 2 /* one more than there is */}) {
    std::vector<uint8_t> b = good;
    put_i32(b, 16, count);
    expect_refused<obstacles_t>(b, ("obstacles_t count " + std::to_string(count)).c_str());
  }
  state_t s;
  io::write_state<Ssttr>(1, 2, Ssttr::State::Zero(), s);
  const std::vector<uint8_t> sb = bytes_of(s);  // hash 8, utime 8, seq 8, model 1, nx at byte 25
  for (const int32_t nx : {-5, 0x20000001, std::numeric_limits<int32_t>::max()}) {
    std::vector<uint8_t> b = sb;
    put_i32(b, 25, nx);
    expect_refused<state_t>(b, ("state_t nx " + std::to_string(nx)).c_str());
  }
  const std::vector<uint8_t> tb = bytes_of(one_sample_trajectory());
  std::vector<uint8_t> b = tb;
  put_i32(b, 29, -1);
  expect_refused<trajectory_t>(b, "trajectory_t num_samples -1");
  b = tb;
  put_i32(b, 25, -1);
  expect_refused<trajectory_t>(b, "trajectory_t nx -1");
  b = tb;
  put_i32(b, 25, 0x40000000);  // nx * num_samples * 8 overflows 32 bits
  put_i32(b, 29, 4);
  expect_refused<trajectory_t>(b, "trajectory_t nx 2^30");
}

TEST(LcmMessages, DecodeRefusesBadStrings) {
  command_t c;
  io::write_command(Command<Ssttr>{}, 1, 2, 3, 4, c);
  const std::vector<uint8_t> good = bytes_of(c);
  // The string, then valid_until_utime (8), stop_manoeuvre and stop_verified (1 each).
  const size_t after = 8 + 1 + 1, nul_at = good.size() - after - 1;
  const size_t len_at = nul_at - c.status_text.size() - 4;
  for (const int32_t len : {0, -1, std::numeric_limits<int32_t>::min()}) {
    std::vector<uint8_t> b = good;
    put_i32(b, len_at, len);
    expect_refused<command_t>(b, ("command_t status_text length " + std::to_string(len)).c_str());
  }
  std::vector<uint8_t> b = good;
  b[nul_at] = 'x';  // no terminating NUL
  expect_refused<command_t>(b, "command_t status_text without its NUL");
  b = good;
  b[len_at + 4] = 0;  // a NUL inside the text
  expect_refused<command_t>(b, "command_t status_text with an inner NUL");
  command_t back;
  EXPECT_TRUE(io::decode(good.data(), static_cast<int>(good.size()), back));
  EXPECT_EQ(back.status_text, c.status_text);
}

/// decode says which field broke a message, its value and the byte it was found at. The expected
/// texts are worked out by hand from msgs/*.lcm (the same words as python/mcbf/lcm_log.py's walk).
template <class Msg>
std::string refusal(const std::vector<uint8_t>& b) {
  Msg m;
  io::RejectionDetail why;
  EXPECT_FALSE(io::decode(b.data(), static_cast<int>(b.size()), m, &why));
  return why.text;
}

TEST(LcmMessages, DecodeNamesTheFieldThatBrokeTheMessage) {
  const Obstacle in[1] = {{1, 2, 0.5, 0.1, -0.2}};
  obstacles_t o;
  io::write_obstacles(10, in, 1, o);
  const std::vector<uint8_t> good = bytes_of(o);  // hash 8, utime 8, count 4 at byte 16, 7 doubles: 76
  ASSERT_EQ(good.size(), 76u);
  std::vector<uint8_t> b = good;
  put_i32(b, 16, -1);
  EXPECT_EQ(refusal<obstacles_t>(b), "obstacles_t: count = -1 < 0 (byte 20 of 76)");
  put_i32(b, 16, std::numeric_limits<int32_t>::max());  // 40 bytes per disc: 85899345880 bytes
  EXPECT_EQ(
      refusal<obstacles_t>(b),
      "obstacles_t: x, y, radius, vx, vy (2147483647 × 40 bytes) needs 85899345880 bytes, 56 left (byte 20 of 76)");
  put_i32(b, 16, 2);  // the first five arrays of 2 discs take 80 bytes; 56 are there
  EXPECT_EQ(refusal<obstacles_t>(b),
            "obstacles_t: x, y, radius, vx, vy (2 × 40 bytes) needs 80 bytes, 56 left (byte 20 of 76)");
  b.assign(good.begin(), good.end() - 8);  // the last disc's radius_error cut off
  EXPECT_EQ(refusal<obstacles_t>(b),
            "obstacles_t: position_error, radius_error (1 × 16 bytes) needs 16 bytes, 8 left (byte 60 of 68)");
  b = good;
  b.push_back(7);
  EXPECT_EQ(refusal<obstacles_t>(b), "obstacles_t: 1 bytes after the end of the message (byte 76 of 77)");
  b.assign(good.begin(), good.begin() + 18);  // cut inside the count
  EXPECT_EQ(refusal<obstacles_t>(b), "obstacles_t: count needs 4 bytes, 2 left (byte 16 of 18)");
  b.assign(good.begin(), good.begin() + 3);
  EXPECT_EQ(refusal<obstacles_t>(b), "obstacles_t: fingerprint needs 8 bytes, 3 left (byte 0 of 3)");
  EXPECT_EQ(refusal<obstacles_t>({}), "obstacles_t: fingerprint needs 8 bytes, 0 left (byte 0 of 0)");

  state_t s;
  io::write_state<Msttr>(1, 2, Msttr::State::Zero(), s);
  const std::vector<uint8_t> sb = bytes_of(s);  // hash 8, utime 8, seq 8, model 1, nx at 25, 8 doubles: 93
  b.assign(sb.begin(), sb.end() - 4);
  EXPECT_EQ(refusal<state_t>(b), "state_t: x (8 × 8 bytes) needs 64 bytes, 60 left (byte 29 of 89)");
  EXPECT_EQ(refusal<obstacles_t>(sb).rfind("obstacles_t: fingerprint ", 0), 0u);
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(state_t::getHash()));
  EXPECT_EQ(refusal<obstacles_t>(sb),
            std::string("obstacles_t: fingerprint ") + hash + " is not that of obstacles_t (byte 0 of 93)");

  command_t c;
  io::write_command(Command<Ssttr>{}, 1, 2, 3, 4, c);
  // hash 8, 3 int64, nu 4, 3 × nu doubles, 1 + 8, status 4, string, then 8 + 1 + 1
  const std::vector<uint8_t> cb = bytes_of(c);
  const size_t nul_at = cb.size() - 10 - 1, len_at = nul_at - c.status_text.size() - 4;
  b = cb;
  put_i32(b, len_at, 0);
  EXPECT_EQ(refusal<command_t>(b),
            "command_t: status_text: string length 0 < 1 (it counts the terminating NUL) "
            "(byte " +
                std::to_string(len_at + 4) + " of " + std::to_string(cb.size()) + ")");
  b = cb;
  b[nul_at] = 'x';
  EXPECT_EQ(refusal<command_t>(b), "command_t: status_text: a string must end with its NUL and hold no other (byte " +
                                       std::to_string(nul_at + 1) + " of " + std::to_string(cb.size()) + ")");

  b = bytes_of(one_sample_trajectory());
  put_i32(b, 25, 0x40000000);  // nx * 8 * num_samples overflows 32 bits (and 64 with a big count)
  put_i32(b, 29, 0x7fffffff);
  EXPECT_EQ(refusal<trajectory_t>(b),
            "trajectory_t: sample_utime (2147483647 × 8 bytes) needs 17179869176 bytes, "
            "48 left (byte 33 of 81)");
  put_i32(b, 29, 4);  // 4 samples: sample_utime takes 32 of the 48 bytes, x needs 4 × 2^33 bytes
  EXPECT_EQ(refusal<trajectory_t>(b),
            "trajectory_t: x (4 × 8589934592 bytes) needs 34359738368 bytes, 16 left "
            "(byte 65 of 81)");
}

TEST(LcmMessages, DecodeIntoReusedMessageClearsOldElements) {
  const Obstacle in[3] = {{1, 2, 0.5, 0, 0}, {3, 4, 0.5, 0, 0}, {5, 6, 0.5, 0, 0}};
  obstacles_t three, none;
  io::write_obstacles(10, in, 3, three);
  io::write_obstacles(20, in, 0, none);
  const std::vector<uint8_t> b3 = bytes_of(three), b0 = bytes_of(none);
  obstacles_t reused;  // as the daemon keeps it
  ASSERT_TRUE(io::decode(b3.data(), static_cast<int>(b3.size()), reused));
  ASSERT_TRUE(io::decode(b0.data(), static_cast<int>(b0.size()), reused));
  Obstacle out[4];
  int n = -1;
  EXPECT_EQ(io::read_obstacles(reused, out, 4, n), io::Rejection::kNone);  // "no obstacles" is accepted
  EXPECT_EQ(n, 0);
}

/// The wire walk in mcbf/lcm/wire.hpp mirrors msgs/*.lcm by hand: every message lcm-gen encodes (random
/// sizes) is accepted, and every proper prefix and one extra byte are refused.
template <class Msg>
void expect_exact_layout(const Msg& m) {
  const std::vector<uint8_t> b = bytes_of(m);
  Msg back;
  ASSERT_TRUE(io::decode(b.data(), static_cast<int>(b.size()), back)) << Msg::getTypeName();
  EXPECT_EQ(bytes_of(back), b) << Msg::getTypeName();
  for (size_t n = 1; n < b.size(); ++n)
    EXPECT_FALSE(io::decode(b.data(), static_cast<int>(n), back)) << Msg::getTypeName() << " prefix " << n;
  std::vector<uint8_t> longer = b;
  longer.push_back(0);
  EXPECT_FALSE(io::decode(longer.data(), static_cast<int>(longer.size()), back)) << Msg::getTypeName();
}

TEST(LcmMessages, WireLayoutMatchesEncoder) {
  std::uniform_int_distribution<int> size(0, 6);
  for (int trial = 0; trial < 5; ++trial) {
    const int n = size(rng), k = size(rng);
    state_t s;
    s.utime = 1;
    s.seq = 2;
    s.model = 0;
    s.nx = n;
    s.x.assign(n, rnd());
    expect_exact_layout(s);
    std::vector<Obstacle> obs(n, Obstacle{rnd(), rnd(), 1.0, rnd(), rnd()});
    obstacles_t o;
    io::write_obstacles(3, obs.data(), n, o);
    expect_exact_layout(o);
    command_t c;
    c.utime = c.state_seq = c.state_utime = 4;
    c.nu = n;
    c.u_safe.assign(n, rnd());
    c.u_nom.assign(n, rnd());
    c.setpoint.assign(n, rnd());
    c.status = 1;
    c.status_text = std::string(static_cast<size_t>(k), 's');
    expect_exact_layout(c);
    diagnostics_t d{};
    d.scenario = std::string(static_cast<size_t>(k), 'a');
    d.model = "msttr";
    d.scheme = "";
    d.num_barriers = n;
    for (int i = 0; i < n; ++i) d.barrier_names.push_back("b" + std::string(static_cast<size_t>(i), 'x'));
    d.barrier_values.assign(n, rnd());
    d.barrier_margins.assign(n, rnd());
    d.controller_status_text = "ok";
    d.last_rejection = std::string(static_cast<size_t>(n), 'r');
    expect_exact_layout(d);
    trajectory_t t{};
    t.model = 0;
    t.nx = k;
    t.num_samples = n;
    t.sample_utime.assign(n, 7);
    t.x.assign(n, std::vector<double>(static_cast<size_t>(k), rnd()));
    expect_exact_layout(t);
  }
}

}  // namespace
