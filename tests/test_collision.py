"""Signed distances: FCL apart, our separating-axis depth in contact (FCL's EPA aborts the
process on some exactly touching pairs)."""
import fcl
import numpy as np
import pytest

from planner.core.geometry import rpy_to_R
from planner.inputs.catalog import make_body
from planner.physics.collision import collision_object, signed_distance


def _box(size, R, p):
    return collision_object(make_body("box", size, 1.0), np.asarray(R, float), np.asarray(p))


def test_the_touching_pair_that_aborted_fcl():
    # Two stacked crates from a generated stairs problem (FCL: "The origin is outside of the
    # polytope"): touching face to face, distance 0.
    R1 = np.array([[0, -1, 0], [0, 0, 1], [-1, 0, 0.0]])
    R2 = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0.0]])
    a = _box([0.44, 0.54, 0.37], R1, [0.9200000762939453, -0.18830394744873047, 0.22])
    b = _box([0.75, 0.56, 0.37], R2, [1.565000057220459, -0.18830394744873047, 0.28])
    assert signed_distance(a, b) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("gap", [-0.1, -0.02, 0.0, 0.05, 0.3])
def test_axis_aligned_boxes(gap):
    a = _box([1.0, 1.0, 1.0], np.eye(3), [0, 0, 0])
    b = _box([1.0, 0.5, 0.5], np.eye(3), [1.0 - 0.25 + gap + 0.25, 0.1, 0.0])
    assert signed_distance(a, b) == pytest.approx(gap, abs=1e-9)


def test_depth_agrees_with_fcl_where_fcl_works():
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(60):
        sa, sb = rng.uniform(0.2, 1.0, 3), rng.uniform(0.2, 1.0, 3)
        Ra, Rb = rpy_to_R(rng.uniform(-np.pi, np.pi, 3)), rpy_to_R(rng.uniform(-np.pi, np.pi, 3))
        pa, pb = np.zeros(3), rng.uniform(-0.5, 0.5, 3)
        ours = signed_distance(_box(sa, Ra, pa), _box(sb, Rb, pb))
        oa = fcl.CollisionObject(fcl.Box(*sa), fcl.Transform(Ra, pa))
        ob = fcl.CollisionObject(fcl.Box(*sb), fcl.Transform(Rb, pb))
        theirs = fcl.distance(oa, ob, fcl.DistanceRequest(enable_signed_distance=True),
                              fcl.DistanceResult())
        if ours < -1e-3:                     # clearly overlapping: EPA is on safe ground
            assert ours == pytest.approx(theirs, abs=1e-4)
            checked += 1
        elif ours > 1e-3:
            assert ours == pytest.approx(theirs, abs=1e-6)
    assert checked >= 10
