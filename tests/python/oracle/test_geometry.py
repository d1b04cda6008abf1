"""Signed distance between a body's footprint rectangle and an obstacle disc, against shapely on
random poses, footprints and discs (far apart, touching, overlapping with the centre outside and
inside the rectangle); the corners; and the per-state clearances of both models."""

import pickle

import numpy as np
import pytest
import shapely
import shapely.affinity

from mcbf import _core

N_CASES = 12000


def random_cases(rng, n):
    """Poses, footprints (ahead, behind, width) and discs (cx, cy, r) in three equal groups:
    anywhere nearby, on the boundary pushed out by the radius (touching, up to ±1 mm), and with
    the centre inside the rectangle."""
    pose = np.column_stack([rng.uniform(-50, 50, n), rng.uniform(-50, 50, n), rng.uniform(-np.pi, np.pi, n)])
    ahead = rng.uniform(0.5, 6.0, n)
    behind = rng.uniform(-0.4, 2.0, n)  # a negative 'behind' puts the rectangle wholly ahead
    width = rng.uniform(0.5, 3.0, n)
    r = rng.uniform(0.1, 3.0, n)
    group = np.arange(n) % 3
    # Local (body-frame) disc centres.
    lx = rng.uniform(-15, 15, n)
    ly = rng.uniform(-15, 15, n)
    # Touching: a boundary point (clamped from a random direction), moved out along the outward
    # normal (diagonal at corners) by r plus a tiny jitter.
    cx, hl, hw = (ahead - behind) / 2, (ahead + behind) / 2, width / 2
    ang = rng.uniform(-np.pi, np.pi, n)
    bx = np.clip(cx + 10 * np.cos(ang), -behind, ahead)
    by = np.clip(10 * np.sin(ang), -hw, hw)
    nx = np.where(np.isclose(np.abs(bx - cx), hl), np.sign(bx - cx), 0.0)
    ny = np.where(np.isclose(np.abs(by), hw), np.sign(by), 0.0)
    norm = np.hypot(nx, ny)
    gap = r + rng.uniform(-1e-3, 1e-3, n)
    touch = group == 1
    lx[touch] = (bx + nx / norm * gap)[touch]
    ly[touch] = (by + ny / norm * gap)[touch]
    inside = group == 2
    lx[inside] = rng.uniform(-behind, ahead)[inside]
    ly[inside] = rng.uniform(-hw, hw)[inside]
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    disc = np.column_stack([pose[:, 0] + c * lx - s * ly, pose[:, 1] + s * lx + c * ly, r])
    return pose, np.column_stack([ahead, behind, width]), disc, group


def shapely_signed_distance(pose, footprint, disc):
    """The same quantity from shapely: the rectangle as a polygon, its exterior's distance to the
    centre, negated when the centre is inside, minus the radius."""
    ahead, behind, width = footprint.T
    local = np.stack(
        [
            np.column_stack([ahead, width / 2]),
            np.column_stack([-behind, width / 2]),
            np.column_stack([-behind, -width / 2]),
            np.column_stack([ahead, -width / 2]),
        ],
        axis=1,
    )
    rectangles = []
    for (x, y, heading), corners in zip(pose, local):
        poly = shapely.Polygon(corners)
        poly = shapely.affinity.rotate(poly, heading, origin=(0, 0), use_radians=True)
        rectangles.append(shapely.affinity.translate(poly, x, y))
    rectangles = np.array(rectangles, dtype=object)
    centres = shapely.points(disc[:, 0], disc[:, 1])
    d = shapely.distance(shapely.get_exterior_ring(rectangles), centres)
    inside = shapely.contains(rectangles, centres)
    return np.where(inside, -d, d) - disc[:, 2], rectangles


def test_signed_distance_agrees_with_shapely(rng):
    pose, footprint, disc, group = random_cases(rng, N_CASES)
    expected, _ = shapely_signed_distance(pose, footprint, disc)
    ours = np.array(
        [
            _core.signed_distance(_core.Pose2(*p), _core.Footprint(*f), _core.Obstacle(d[0], d[1], d[2]))
            for p, f, d in zip(pose, footprint, disc)
        ]
    )
    np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-9)
    # The groups are what they claim: apart/overlapping mixed, touching within 1 mm, inside < -r.
    assert np.any(ours[group == 0] > 0) and np.any(ours[group == 0] < 0)
    assert np.all(np.abs(ours[group == 1]) <= 1e-3 + 1e-9)
    assert np.all(ours[group == 2] <= -disc[group == 2, 2] + 1e-12)
    # Overlap with the centre outside the rectangle occurs too.
    outside_overlap = (ours < 0) & (ours > -disc[:, 2])
    assert np.count_nonzero(outside_overlap) > 100


def test_point_signed_distance_agrees_with_shapely(rng):
    pose, footprint, disc, _ = random_cases(rng, 3000)
    expected, _ = shapely_signed_distance(pose, footprint, disc)
    ours = np.array(
        [_core.signed_distance(_core.Pose2(*p), _core.Footprint(*f), d[:2]) for p, f, d in zip(pose, footprint, disc)]
    )
    np.testing.assert_allclose(ours, expected + disc[:, 2], rtol=0, atol=1e-9)


def test_exact_contact_is_zero():
    pose, fp = _core.Pose2(2.0, -1.0, 0.7), _core.Footprint(4.0, 1.0, 2.0)
    c, s = np.cos(0.7), np.sin(0.7)

    def world(lx, ly):
        return 2.0 + c * lx - s * ly, -1.0 + s * lx + c * ly

    # Beside the left side, ahead of the front edge, diagonal from the rear-right corner.
    for lx, ly, r in [(1.0, 1.0 + 0.5, 0.5), (4.0 + 2.0, 0.3, 2.0), (-1.0 - 0.6, -1.0 - 0.8, 1.0)]:
        assert _core.signed_distance(pose, fp, _core.Obstacle(*world(lx, ly), r)) == pytest.approx(0.0, abs=1e-12)


def test_corners_match_shapely_and_are_counter_clockwise(rng):
    pose, footprint, disc, _ = random_cases(rng, 500)
    _, rectangles = shapely_signed_distance(pose, footprint, disc)
    for p, f, rect in zip(pose, footprint, rectangles):
        corners = _core.footprint_corners(_core.Pose2(*p), _core.Footprint(*f))
        assert corners.shape == (4, 2)
        np.testing.assert_allclose(corners, np.array(rect.exterior.coords)[:4], atol=1e-12)
        assert shapely.LinearRing(corners).is_ccw
        assert shapely.Polygon(corners).area == pytest.approx((f[0] + f[1]) * f[2], rel=1e-12)
        # Front-left first: ahead of the pose and to its left.
        rel = corners[0] - p[:2]
        heading = np.array([np.cos(p[2]), np.sin(p[2])])
        assert rel @ heading == pytest.approx(f[0]) and heading[0] * rel[1] - heading[1] * rel[0] == pytest.approx(
            f[2] / 2
        )


def test_clearance_of_each_body(model, make_states, rng):
    obstacles = [
        _core.Obstacle(x, y, r)
        for x, y, r in zip(rng.uniform(-60, 60, 8), rng.uniform(-60, 60, 8), rng.uniform(0.3, 2.0, 8))
    ]
    for x in make_states(model, 200):
        table = {}
        for body in (_core.Body.TRACTOR, _core.Body.TRAILER):
            pose, fp = model.pose(x, body), model.footprint(body)
            corners = _core.body_corners(model, x, body)
            np.testing.assert_array_equal(corners, _core.footprint_corners(pose, fp))
            poly = shapely.Polygon(corners)
            for k, ob in enumerate(obstacles):
                d = _core.clearance(model, x, body, ob)
                assert d == _core.signed_distance(pose, fp, ob)
                centre = shapely.Point(ob.x, ob.y)
                expected = (-1 if poly.contains(centre) else 1) * poly.exterior.distance(centre) - ob.radius
                assert d == pytest.approx(expected, abs=1e-9)
                table[(body, k)] = d
        best = _core.min_clearance(model, x, obstacles)
        assert best.distance == min(table.values())
        assert table[(best.body, best.obstacle)] == best.distance


def test_min_clearance_without_obstacles(msttr):
    best = _core.min_clearance(msttr, np.zeros(8), [])
    assert best.distance == np.inf and best.obstacle == -1


def test_obstacle_fields_and_motion():
    ob = _core.Obstacle(1.0, 2.0, radius=0.5, vx=1.0, vy=-2.0)
    later = ob.advanced(0.5)
    assert (later.x, later.y, later.radius, later.vx, later.vy) == (1.5, 1.0, 0.5, 1.0, -2.0)
    ob.radius = 2.0
    assert ob.radius == 2.0
    with pytest.raises(ValueError, match=r"obstacle\.radius = -1: expected a number >= 0"):
        ob.radius = -1.0
    assert repr(pickle.loads(pickle.dumps(ob))) == repr(ob)
