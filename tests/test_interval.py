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
