"""Interval arithmetic: every enclosure contains every value the exact operation takes."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.core.interval import Interval, atan2

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@st.composite
def interval_and_point(draw, lo=-1e3, hi=1e3):
    a = draw(st.floats(lo, hi, allow_nan=False))
    b = draw(st.floats(lo, hi, allow_nan=False))
    a, b = min(a, b), max(a, b)
    t = draw(st.floats(0, 1))
    return Interval(np.array([a]), np.array([b])), min(max(a + t * (b - a), a), b)


def _inside(iv: Interval, value: float) -> bool:
    return bool(iv.lo[0] <= value <= iv.hi[0])


@settings(max_examples=300, deadline=None)
@given(interval_and_point(), interval_and_point())
def test_arithmetic_encloses(xa, ya):
    (x, px), (y, py) = xa, ya
    assert _inside(x + y, px + py)
    assert _inside(x - y, px - py)
    assert _inside(x * y, px * py)
    assert _inside(x.square(), px * px)
    assert _inside(x.abs(), abs(px))
    assert _inside(x.min(y), min(px, py)) and _inside(x.max(y), max(px, py))
    if py != 0:
        assert _inside(x / y, px / py)


@settings(max_examples=300, deadline=None)
@given(interval_and_point(-50, 50))
def test_functions_enclose(xa):
    x, p = xa
    assert _inside(x.sin(), np.sin(p))
    assert _inside(x.cos(), np.cos(p))
    if p >= 0:
        assert _inside(x.sqrt(), np.sqrt(p))
    c = Interval(np.clip(x.lo / 50, -1, 1), np.clip(x.hi / 50, -1, 1))
    assert _inside(c.acos(), np.arccos(np.clip(p / 50, -1, 1)))


@settings(max_examples=300, deadline=None)
@given(interval_and_point(-5, 5), interval_and_point(-5, 5))
def test_atan2_encloses_the_angle(ya, xa):
    (y, py), (x, px) = ya, xa
    assert _inside(atan2(y, x), np.arctan2(py, px))


def test_enclosures_are_tight_for_points_and_safe_at_zero():
    p = Interval(np.array([2.0]), np.array([2.0]))
    assert (p * 3).hi[0] - (p * 3).lo[0] < 1e-13
    across = Interval(np.array([-1.0]), np.array([1.0]))
    assert np.isinf((p / across).lo[0]) and np.isinf((p / across).hi[0])
    assert (Interval(np.array([0.0]), np.array([0.0])) * Interval(
        np.array([-np.inf]), np.array([np.inf]))).lo[0] <= 0


def test_a_single_interval_applies_to_every_box():
    """A 0-d interval (a constant's range) against two boxes: each box gets it, whatever the
    count (two boxes are where bounds and boxes could be confused), on either side and with
    plain arrays of points."""
    c = Interval(1.0, 2.0)
    boxes = Interval(np.array([0.0, 10.0]), np.array([1.0, 11.0]))
    for got, lo, hi in [(c + boxes, [1, 11], [3, 13]), (boxes + c, [1, 11], [3, 13]),
                        (c - boxes, [0, -10], [2, -8]), (boxes * c, [0, 10], [2, 22]),
                        (c * np.array([1.0, -1.0]), [1, -2], [2, -1]),
                        (np.array([1.0, -1.0]) - c, [-1, -3], [0, -2]),
                        (c.min(boxes), [0, 1], [1, 2]), (c.hull(boxes), [0, 1], [2, 11]),
                        (c.clip(lo=np.array([1.5, 0.0])), [1.5, 1], [2, 2]),
                        (atan2(c, boxes), np.arctan2([1, 1], [1, 11]),
                         np.arctan2([2, 2], [0, 10]))]:
        assert got.lo.shape == (2,) and got.hi.shape == (2,)
        assert np.allclose(got.lo, lo, atol=1e-12) and np.allclose(got.hi, hi, atol=1e-12)
        assert np.all(got.lo <= np.asarray(lo, float)) and np.all(got.hi >= np.asarray(hi, float))
