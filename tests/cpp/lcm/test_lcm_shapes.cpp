// obstacle_shapes_t (msgs/obstacle_shapes_t.lcm): every kind through encode → memq:// → decode → read
// unchanged; every malformed message refused whole, by the field and the obstacle's index; reading
// allocates nothing (but the words of a shape validate() refuses); and obstacles_t, the disc message, is the message it
// was.

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "mcbf/lcm/wire.hpp"

namespace {

using namespace mcbf;
namespace io = mcbf::lcm_io;

/// One of each kind, posed, moving and turning: a disc, a box, a pentagon, a wall, and a second disc.
std::vector<Obstacle> scene() {
  const Point2<double> pentagon[5] = {{10, 0}, {12, 1}, {11.5, 3}, {9.5, 3.2}, {8.8, 1.4}};
  std::vector<Obstacle> s;
  s.push_back(Obstacle::disc(1.5, -2.0, 0.7, 0.3, -0.1));
  s.push_back(Obstacle::box(20.0, 3.0, 0.4, 4.5, 2.0, -1.0, 0.5, 0.05));
  s.push_back(Obstacle::polygon(pentagon, 5));
  s.push_back(Obstacle::segment(-5.0, 8.0, 25.0, 8.0, 0.3));
  s.push_back(Obstacle{-3.0, 4.0, 1.25, 0.0, 0.0});
  s[2].radius = 0.2;                                    // a rounded polygon
  s[1].position_error = 0.1, s[1].radius_error = 0.05;  // declared errors: a tracked box,
  s[3].position_error = 0.02;                           // a surveyed wall (its radius error the default)
  for (const Obstacle& o : s) o.validate("scene");
  return s;
}

std::vector<uint8_t> bytes_of(const obstacle_shapes_t& m) {
  std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

void expect_same(const Obstacle& a, const Obstacle& b, int j) {
  EXPECT_EQ(a.kind, b.kind) << j;
  EXPECT_EQ(a.x, b.x) << j;  // bit-exact: doubles travel unchanged
  EXPECT_EQ(a.y, b.y) << j;
  EXPECT_EQ(a.heading, b.heading) << j;
  EXPECT_EQ(a.radius, b.radius) << j;
  EXPECT_EQ(a.vx, b.vx) << j;
  EXPECT_EQ(a.vy, b.vy) << j;
  EXPECT_EQ(a.yaw_rate, b.yaw_rate) << j;
  EXPECT_EQ(a.position_error, b.position_error) << j;
  EXPECT_EQ(a.radius_error, b.radius_error) << j;
  ASSERT_EQ(a.num_vertices, b.num_vertices) << j;
  for (int i = 0; i < a.num_vertices; ++i) {
    EXPECT_EQ(a.vertices[i].x, b.vertices[i].x) << j << " vertex " << i;
    EXPECT_EQ(a.vertices[i].y, b.vertices[i].y) << j << " vertex " << i;
  }
}

TEST(LcmShapes, EveryKindRoundTripsOverMemq) {
  const std::vector<Obstacle> in = scene();
  obstacle_shapes_t m;
  io::write_obstacle_shapes(123456, in.data(), static_cast<int>(in.size()), m);
  EXPECT_EQ(m.total_vertices, 1 + 4 + 5 + 2 + 1);
  const std::vector<double> position = {-1.0, 0.1, -1.0, 0.02, -1.0}, radius = {-1.0, 0.05, -1.0, -1.0, -1.0};
  EXPECT_EQ(m.position_error, position);  // scene()'s, by hand
  EXPECT_EQ(m.radius_error, radius);

  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  struct Sink {
    std::vector<uint8_t> bytes;
    void on(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      const auto* p = static_cast<const uint8_t*>(rbuf->data);
      bytes.assign(p, p + rbuf->data_size);
    }
  } sink;
  lcm.subscribe(io::kObstacleShapesChannel, &Sink::on, &sink);
  ASSERT_EQ(lcm.publish(io::kObstacleShapesChannel, &m), 0);
  ASSERT_GT(lcm.handleTimeout(1000), 0);

  obstacle_shapes_t back;
  io::RejectionDetail why;
  ASSERT_TRUE(io::decode(sink.bytes.data(), static_cast<int>(sink.bytes.size()), back, &why)) << why.text;
  std::vector<Obstacle> out(8);
  int n = -1;
  ASSERT_EQ(io::read_obstacle_shapes(back, out.data(), 8, n, &why), io::Rejection::kNone) << why.text;
  EXPECT_EQ(back.utime, 123456);
  ASSERT_EQ(n, static_cast<int>(in.size()));
  for (int j = 0; j < n; ++j) expect_same(out[j], in[j], j);

  obstacle_shapes_t none;
  io::write_obstacle_shapes(5, nullptr, 0, none);
  const std::vector<uint8_t> b = bytes_of(none);
  ASSERT_TRUE(io::decode(b.data(), static_cast<int>(b.size()), back));  // into the reused message
  EXPECT_EQ(io::read_obstacle_shapes(back, out.data(), 8, n), io::Rejection::kNone);
  EXPECT_EQ(n, 0);
}

TEST(LcmShapes, WireWalkMatchesTheEncoder) {
  const std::vector<Obstacle> in = scene();
  for (int count = 0; count <= static_cast<int>(in.size()); ++count) {
    obstacle_shapes_t m;
    io::write_obstacle_shapes(7, in.data(), count, m);
    const std::vector<uint8_t> b = bytes_of(m);
    obstacle_shapes_t back;
    ASSERT_TRUE(io::decode(b.data(), static_cast<int>(b.size()), back)) << count;
    EXPECT_EQ(bytes_of(back), b);
    for (std::size_t k = 1; k < b.size(); ++k)
      EXPECT_FALSE(io::decode(b.data(), static_cast<int>(k), back)) << count << " prefix " << k;
    std::vector<uint8_t> longer = b;
    longer.push_back(0);
    EXPECT_FALSE(io::decode(longer.data(), static_cast<int>(longer.size()), back));
  }
}

void put_i32(std::vector<uint8_t>& b, std::size_t at, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<uint8_t>(u >> (24 - 8 * i));
}

TEST(LcmShapes, DecodeNamesALyingCount) {
  const std::vector<Obstacle> in = scene();
  obstacle_shapes_t m;
  io::write_obstacle_shapes(7, in.data(), 2, m);  // a disc and a box: 5 vertices
  const std::vector<uint8_t> good = bytes_of(m);
  // hash 8, utime 8, count at 16, kind 2 × 1, 7 × 2 doubles, num_vertices 2 × 1: total_vertices at 136;
  // 5 × 2 vertex doubles, then 2 × 2 declared errors.
  ASSERT_EQ(good.size(), 140u + 5 * 16 + 2 * 16);
  obstacle_shapes_t back;
  io::RejectionDetail why;
  std::vector<uint8_t> b = good;
  put_i32(b, 16, -1);
  EXPECT_FALSE(io::decode(b.data(), static_cast<int>(b.size()), back, &why));
  EXPECT_STREQ(why.text, "obstacle_shapes_t: count = -1 < 0 (byte 20 of 252)");
  b = good;
  put_i32(b, 136, std::numeric_limits<int32_t>::max());
  EXPECT_FALSE(io::decode(b.data(), static_cast<int>(b.size()), back, &why));
  EXPECT_STREQ(why.text,
               "obstacle_shapes_t: vertex_x, vertex_y (2147483647 × 16 bytes) needs 34359738352 bytes, 112 left "
               "(byte 140 of 252)");
  b = good;
  put_i32(b, 136, 4);  // one vertex fewer than there are: 16 bytes left over
  EXPECT_FALSE(io::decode(b.data(), static_cast<int>(b.size()), back, &why));
  EXPECT_STREQ(why.text, "obstacle_shapes_t: 16 bytes after the end of the message (byte 236 of 252)");
  b.assign(good.begin(), good.end() - 1);  // the last declared error cut short
  EXPECT_FALSE(io::decode(b.data(), static_cast<int>(b.size()), back, &why));
  EXPECT_STREQ(why.text,
               "obstacle_shapes_t: position_error, radius_error (2 × 16 bytes) needs 32 bytes, 31 left "
               "(byte 220 of 251)");
}

/// A good message of scene(), broken by `edit`, is refused for `reason` with exactly `text`, and the
/// output is left as it was.
template <class Edit>
void expect_refused(Edit edit, io::Rejection reason, const std::string& text, int capacity = 8) {
  const std::vector<Obstacle> in = scene();
  obstacle_shapes_t m;
  io::write_obstacle_shapes(10, in.data(), static_cast<int>(in.size()), m);
  edit(m);
  std::vector<Obstacle> out(8, Obstacle::disc(99, 99, 9));
  int n = -7;
  io::RejectionDetail why;
  EXPECT_EQ(io::read_obstacle_shapes(m, out.data(), capacity, n, &why), reason) << text;
  EXPECT_EQ(why.text, text);
  EXPECT_EQ(n, -7) << text;
  for (const Obstacle& o : out) EXPECT_EQ(o.x, 99.0) << text;
}

TEST(LcmShapes, MalformedMessagesAreRefusedByFieldAndIndex) {
  using R = io::Rejection;
  expect_refused([](obstacle_shapes_t&) {}, R::kCount, "count = 5: expected 0 to 4", 4);
  expect_refused([](obstacle_shapes_t& m) { m.utime = -1; }, R::kTime, "utime = -1: expected >= 0");
  expect_refused([](obstacle_shapes_t& m) { m.count = -2; }, R::kCount, "count = -2: expected 0 to 8");
  expect_refused([](obstacle_shapes_t& m) { m.heading.pop_back(); }, R::kSize, "array lengths differ from count = 5");
  expect_refused([](obstacle_shapes_t& m) { m.num_vertices.push_back(1); }, R::kSize,
                 "array lengths differ from count = 5");
  expect_refused([](obstacle_shapes_t& m) { m.vertex_y.pop_back(); }, R::kSize,
                 "vertex_x, vertex_y lengths differ from total_vertices = 13");
  expect_refused(
      [](obstacle_shapes_t& m) {
        m.total_vertices = 14;
        m.vertex_x.push_back(0.0);
        m.vertex_y.push_back(0.0);
      },
      R::kSize, "total_vertices = 14: expected the sum of num_vertices, 13");
  expect_refused([](obstacle_shapes_t& m) { m.kind[3] = 4; }, R::kKind,
                 "kind[3] = 4: expected 0 (disc), 1 (box), 2 (polygon) or 3 (segment)");
  expect_refused([](obstacle_shapes_t& m) { m.kind[0] = -1; }, R::kKind,
                 "kind[0] = -1: expected 0 (disc), 1 (box), 2 (polygon) or 3 (segment)");
  // A vertex count its kind cannot have (the vertices themselves still add up).
  expect_refused([](obstacle_shapes_t& m) { m.kind[1] = 3; }, R::kVertices, "num_vertices[1] = 4: a segment has 2");
  expect_refused([](obstacle_shapes_t& m) { m.kind[3] = 1; }, R::kVertices, "num_vertices[3] = 2: a box has 4");
  expect_refused([](obstacle_shapes_t& m) { m.kind[3] = 0; }, R::kVertices, "num_vertices[3] = 2: a disc has 1");
  expect_refused([](obstacle_shapes_t& m) { m.kind[0] = 2; }, R::kVertices,
                 "num_vertices[0] = 1: a polygon has 3 to 8");
  expect_refused(
      [](obstacle_shapes_t& m) {
        m.num_vertices[2] = 9;
        m.total_vertices += 4;
        for (int i = 0; i < 4; ++i) m.vertex_x.push_back(0.0), m.vertex_y.push_back(0.0);
      },
      R::kVertices, "num_vertices[2] = 9: a polygon has 3 to 8");
  expect_refused([](obstacle_shapes_t& m) { m.radius_error.pop_back(); }, R::kSize,
                 "array lengths differ from count = 5");
  expect_refused([](obstacle_shapes_t& m) { m.position_error[3] = std::nan(""); }, R::kNonFinite,
                 "position_error[3] = nan: expected a finite number (negative: the default)");
  expect_refused([](obstacle_shapes_t& m) { m.radius_error[1] = INFINITY; }, R::kNonFinite,
                 "radius_error[1] = inf: expected a finite number (negative: the default)");
  expect_refused([](obstacle_shapes_t& m) { m.heading[2] = std::nan(""); }, R::kNonFinite,
                 "heading[2] = nan: expected a finite number");
  expect_refused([](obstacle_shapes_t& m) { m.yaw_rate[4] = INFINITY; }, R::kNonFinite,
                 "yaw_rate[4] = inf: expected a finite number");
  expect_refused(
      [](obstacle_shapes_t& m) {
        m.vertex_x[6] = 10.0;
        m.vertex_y[6] = std::nan("");
      },
      R::kNonFinite, "vertex_x[6], vertex_y[6] = 10, nan (obstacle 2): expected finite numbers");
  // Obstacle::validate's checks, in its words, with the obstacle's index.
  expect_refused(
      [](obstacle_shapes_t& m) {  // the pentagon's third vertex moved in to its centre
        m.vertex_x[7] = 0.0;
        m.vertex_y[7] = 0.0;
      },
      R::kShape, "obstacles[2].vertices[2]: the core is not convex and counter-clockwise there");
  expect_refused(
      [](obstacle_shapes_t& m) {  // the box's vertices clockwise
        std::swap(m.vertex_x[1], m.vertex_x[3]);
        std::swap(m.vertex_y[1], m.vertex_y[3]);
      },
      R::kShape, "obstacles[1].vertices[1]: the core is not convex and counter-clockwise there");
  expect_refused([](obstacle_shapes_t& m) { m.radius[4] = 0.0; }, R::kShape,
                 "obstacles[4].radius = 0: a disc needs a radius > 0");
  expect_refused([](obstacle_shapes_t& m) { m.radius[1] = -0.5; }, R::kShape,
                 "obstacles[1].radius = -0.5: expected a number >= 0");
  expect_refused(
      [](obstacle_shapes_t& m) {
        m.vertex_x[11] = m.vertex_x[10];
        m.vertex_y[11] = m.vertex_y[10];
      },
      R::kShape, "obstacles[3]: a segment's two ends are the same point");
}

TEST(LcmShapes, ReadingAllocatesNothing) {
  const std::vector<Obstacle> in = scene();
  obstacle_shapes_t m, bad, reused;
  io::write_obstacle_shapes(10, in.data(), static_cast<int>(in.size()), m);
  bad = m;
  bad.kind[4] = static_cast<int8_t>(ShapeKind::kPolygon);  // a polygon of 1 vertex (a shape refused by
                                                           // validate() allocates its words)
  const std::vector<uint8_t> b = bytes_of(m);
  ASSERT_TRUE(io::decode(b.data(), static_cast<int>(b.size()), reused));  // the vectors grown once
  std::vector<Obstacle> out(8);
  int n = 0;
  io::RejectionDetail why;
  test::AllocationCounter counter;
  for (int k = 0; k < 10; ++k) {
    EXPECT_TRUE(io::decode(b.data(), static_cast<int>(b.size()), reused));
    EXPECT_EQ(io::read_obstacle_shapes(reused, out.data(), 8, n, &why), io::Rejection::kNone);
    EXPECT_EQ(io::read_obstacle_shapes(bad, out.data(), 8, n, &why), io::Rejection::kVertices);
    io::write_obstacle_shapes(10, in.data(), static_cast<int>(in.size()), m);
  }
  EXPECT_EQ(counter.count(), 0u);
}

TEST(LcmShapes, TheDiscMessagesFingerprintIsPinned) {
  // The fingerprint lcm-gen derives from obstacles_t's fields. Every field added changes it, and a
  // sender built or a log recorded before is then refused (decode_failure: fingerprint): a change
  // here is a deliberate break of the wire, said in docs/lcm.md. The declared errors were the last
  // (0x0d59ed9f5b7ec6e9 before them).
  EXPECT_EQ(static_cast<uint64_t>(obstacles_t::getHash()), 0x172920e8ffad892dull);
  const Obstacle in[2] = {Obstacle::disc(1, 2, 0.5, 0.1, -0.2), Obstacle::disc(-3, 4, 2, 0, 0)};
  obstacles_t m;
  io::write_obstacles(10, in, 2, m);
  EXPECT_EQ(m.getEncodedSize(), 8 + 8 + 4 + 2 * 7 * 8);
  Obstacle out[2];
  int n = 0;
  ASSERT_EQ(io::read_obstacles(m, out, 2, n), io::Rejection::kNone);
  EXPECT_EQ(out[1].radius, 2.0);
  EXPECT_TRUE(out[0].is_disc() && out[1].is_disc());
  // The shapes message carries a different type: neither decodes as the other.
  obstacle_shapes_t s;
  io::write_obstacle_shapes(10, in, 2, s);
  const std::vector<uint8_t> sb = bytes_of(s);
  obstacles_t as_discs;
  EXPECT_FALSE(io::decode(sb.data(), static_cast<int>(sb.size()), as_discs));
  EXPECT_NE(obstacles_t::getHash(), obstacle_shapes_t::getHash());
}

}  // namespace
