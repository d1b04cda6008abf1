// The LCM message types over memq:// (encode → publish → receive → decode, field by field), and the
// validated conversions of cpp/apps/lcm_io.hpp: every rejection reason, and write → read identity.

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../../cpp/apps/lcm_io.hpp"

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
  m.status = static_cast<int>(ControllerStatus::kStaleState);
  m.status_text = to_string(ControllerStatus::kStaleState);
  const command_t r = round_trip(m);
  EXPECT_EQ(r.utime, 7);
  EXPECT_EQ(r.state_seq, -1);
  EXPECT_EQ(r.state_utime, -1);
  ASSERT_EQ(r.nu, 3);
  EXPECT_EQ(r.u_safe, m.u_safe);
  EXPECT_EQ(r.u_nom, m.u_nom);
  EXPECT_EQ(r.status, m.status);
  EXPECT_EQ(r.status_text, "stale_state");
}

TEST(LcmMessages, DiagnosticsRoundTrip) {
  diagnostics_t m;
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
  const diagnostics_t r = round_trip(m);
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
}

TEST(LcmIo, CommandWriteRead) {
  Command<Ssttr> c;
  c.u_safe << 0.5, -0.1;
  c.u_nom << 1.0, 0.2;
  c.status = ControllerStatus::kRelaxed;
  command_t m;
  io::write_command(c, 5, 3, 600000, m);
  EXPECT_EQ(m.status_text, "relaxed");
  Ssttr::Input u;
  ASSERT_EQ(io::read_command<Ssttr>(m, u), io::Rejection::kNone);
  EXPECT_EQ(u, c.u_safe);
  Msttr::Input v;
  EXPECT_EQ(io::read_command<Msttr>(m, v), io::Rejection::kSize);
  m.u_safe[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(io::read_command<Ssttr>(m, u), io::Rejection::kNonFinite);
}

}  // namespace
