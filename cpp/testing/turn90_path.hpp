#pragma once
// The path the tracking tests drive: turn90's shape, a 30 m straight, a left quarter arc and a 40 m
// straight, with the arc's radius (and the start pose) chosen by each test.

#include <cmath>

#include "mcbf/tracking/reference.hpp"

namespace mcbf::test {

inline ReferenceConfig turn90_path(double arc_radius, Pose2<double> start = Pose2<double>{0.0, 0.0, 0.0}) {
  ReferenceConfig c;
  c.start = start;
  c.segments = {PathSegment::make_line(30.0), PathSegment::make_arc(arc_radius, M_PI / 2),
                PathSegment::make_line(40.0)};
  return c;
}

}  // namespace mcbf::test
