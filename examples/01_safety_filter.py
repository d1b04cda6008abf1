"""01 — the safety filter on its own: one state, a few obstacles, a nominal input that would drive
into one of them. The filter returns the input closest to the nominal that keeps every barrier
h >= 0 (one per body point and obstacle, two per steering or articulation limit).
Twin: 01_safety_filter.cpp."""

import sys

import numpy as np

from mcbf import _core

# The paper's multi-steering tractor-trailer and the default multi-CBF configuration: each body's box
# covered by discs on its axis (4 on the tractor, 5 on the trailer), each disc with the gains of its own
# relative degree. (_core.paper_safety_config(model) is the paper's one disc per body; the filter
# refuses it for these boxes, which stick out of those discs.)
model = _core.Msttr()
safety_filter = _core.SafetyFilter(model, _core.default_safety_config(model))

# State [x1, y1, v, a, θ, ψ, δ1, δ2]: the tractor at the origin, heading east (+x) at 4 m/s, the
# trailer straight behind it, the wheels straight.
x = np.array([0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0])
# Discs [x, y, radius] in metres: one nearly straight ahead, two off to the sides.
obstacles = np.array([[15.0, 0.5, 1.0], [10.0, 10.0, 1.0], [25.0, -8.0, 1.5]])
# The nominal input [J (jerk), ω1, ω2 (steering rates)]: speed up, straight on — into the first disc.
u_nom = np.array([1.0, 0.0, 0.0])

result = safety_filter.filter(x, obstacles, u_nom)

print(f"u_nom  = [{u_nom[0]:+.3f}, {u_nom[1]:+.3f}, {u_nom[2]:+.3f}]  (J, omega1, omega2)")
print(f"u_safe = [{result.u_safe[0]:+.3f}, {result.u_safe[1]:+.3f}, {result.u_safe[2]:+.3f}]")
print(f"status = {result.status_name}, guarantee holds: {'yes' if result.guarantee_holds else 'no'}")
# Obstacle barriers only: they are in m², the steering and articulation limits in radians.
lowest = int(np.argmin(np.where(result.is_state_limit, np.inf, result.h)))
active = [name for name, is_active in zip(result.names, result.active) if is_active]
print(f"smallest barrier: {result.names[lowest]}, h = {result.h[lowest]:.2f} m^2 (of {result.num_barriers} barriers)")
print(f"rows that shaped u_safe: {', '.join(active) or 'none'}")

# What "it worked" means here: the QP was solved with every barrier row (no slack), the filter changed
# the input, and every row holds at the input it returned.
ok = (
    result.status == _core.SafetyStatus.OK
    and result.guarantee_holds
    and np.linalg.norm(result.u_safe - u_nom) > 1e-3
    and bool(np.all(result.margins >= -1e-9))
)
if not ok:
    sys.exit("01_safety_filter: unexpected result")
