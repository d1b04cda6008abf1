#pragma once
// The percentiles the benchmark loops (mcbf-bench-step, mcbf-soak, mcbf-latency-probe) report of a
// sample of times, and their JSON: nearest-rank p50 / p99 / p99.9, max, mean and the sample's size.
// An empty sample has no percentiles: NaN, written as null.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace mcbf::bench {

struct Percentiles {
  double p50 = NAN, p99 = NAN, p999 = NAN, max = NAN, mean = NAN;
  long long n = 0;
};

inline Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(std::lround(q * (v.size() - 1))))];
  };
  double sum = 0.0;
  for (double d : v) sum += d;
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = v.back();
  p.mean = sum / static_cast<double>(v.size());
  p.n = static_cast<long long>(v.size());
  return p;
}

inline std::string json(const Percentiles& p) {
  auto number = [](double x) {
    if (!std::isfinite(x)) return std::string("null");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", x);
    return std::string(buf);
  };
  return "{\"p50\": " + number(p.p50) + ", \"p99\": " + number(p.p99) + ", \"p999\": " + number(p.p999) +
         ", \"max\": " + number(p.max) + ", \"mean\": " + number(p.mean) + ", \"n\": " + std::to_string(p.n) + "}";
}

}  // namespace mcbf::bench
