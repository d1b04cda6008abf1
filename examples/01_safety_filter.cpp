// 01 — the safety filter on its own: one state, a few obstacles, a nominal input that would drive
// into one of them. The filter returns the input closest to the nominal that keeps every barrier
// h >= 0 (one per body point and obstacle, two per steering or articulation limit).
// Twin: 01_safety_filter.py.

#include <cstdio>
#include <string>

#include <mcbf/mcbf.hpp>

int main() {
  // The paper's multi-steering tractor-trailer and the default multi-CBF configuration: each body's
  // box covered by discs on its axis (4 on the tractor, 5 on the trailer), each disc with the gains of
  // its own relative degree. (A scenario file gives its own: mcbf::filter_config(scenario, model,
  // scheme). mcbf::paper_config(model) is the paper's one disc per body; the filter refuses it for
  // these boxes, which stick out of those discs.)
  const mcbf::Msttr model;
  // The capacity (8 obstacles) is a template argument: the filter's storage is fixed, so filter()
  // never allocates, and a control loop can call it at any rate.
  using Filter = mcbf::SafetyFilter<mcbf::Msttr, 8>;
  Filter filter(model, mcbf::default_config(model));

  // State [x1, y1, v, a, θ, ψ, δ1, δ2]: the tractor at the origin, heading east (+x) at 4 m/s,
  // the trailer straight behind it, the wheels straight.
  mcbf::Msttr::State x;
  x << 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  // Discs {x, y, radius} in metres: one nearly straight ahead, two off to the sides.
  const mcbf::Obstacle obstacles[] = {{15.0, 0.5, 1.0}, {10.0, 10.0, 1.0}, {25.0, -8.0, 1.5}};
  // The nominal input [J (jerk), ω1, ω2 (steering rates)]: speed up, straight on — into the first disc.
  mcbf::Msttr::Input u_nom;
  u_nom << 1.0, 0.0, 0.0;

  // The result holds every barrier's diagnostics; a control loop keeps one and reuses it.
  Filter::Result result;
  const mcbf::SafetyStatus status = filter.filter(x, mcbf::ObstacleView{obstacles, 3}, u_nom, result);

  std::printf("u_nom  = [%+.3f, %+.3f, %+.3f]  (J, omega1, omega2)\n", u_nom[0], u_nom[1], u_nom[2]);
  std::printf("u_safe = [%+.3f, %+.3f, %+.3f]\n", result.u_safe[0], result.u_safe[1], result.u_safe[2]);
  std::printf("status = %s, guarantee holds: %s\n", mcbf::to_string(status), result.guarantee_holds() ? "yes" : "no");
  // Obstacle barriers only: they are in m², the steering and articulation limits in radians.
  int lowest = -1;
  std::string active;
  for (int i = 0; i < result.num_barriers; ++i) {
    const auto& b = result.barriers[i];
    if (b.id.kind == mcbf::BarrierKind::kObstacle && (lowest < 0 || b.h < result.barriers[lowest].h)) lowest = i;
    if (b.active) active += (active.empty() ? "" : ", ") + filter.barrier_name(b.id);
  }
  std::printf("smallest barrier: %s, h = %.2f m^2 (of %d barriers)\n",
              filter.barrier_name(result.barriers[lowest].id).c_str(), result.barriers[lowest].h, result.num_barriers);
  std::printf("rows that shaped u_safe: %s\n", active.empty() ? "none" : active.c_str());

  // What "it worked" means here: the QP was solved with every barrier row (no slack), the filter
  // changed the input, and every row holds at the input it returned.
  bool ok = status == mcbf::SafetyStatus::kOk && result.guarantee_holds() && (result.u_safe - u_nom).norm() > 1e-3;
  for (int i = 0; i < result.num_barriers; ++i) ok = ok && result.barriers[i].margin >= -1e-9;
  if (!ok) {
    std::fprintf(stderr, "01_safety_filter: unexpected result\n");
    return 1;
  }
  return 0;
}
