"""Interval arithmetic over arrays of boxes, rounded outward: the enclosures a certificate of
infeasibility (``certify``) is built from.

An ``Interval`` holds its lower and upper bounds in one numpy array (``b[0]``, ``b[1]``; one
entry per box; ``lo`` and ``hi`` are views of it, not to be written); every operation returns
bounds that contain every value the exact operation takes over the inputs'
ranges. Rounding: numpy's +, -, *, / and sqrt are correctly rounded (within half an ulp) and
libm's sin, cos, acos, atan2 within one or two ulps, so each result is widened outward by
WIDEN of its magnitude (2^-50: four ulps, of which the widening's own rounding takes half
one) plus the smallest subnormal; a NaN bound becomes an infinite one (no claim).

Why our own: the interval libraries for Python (mpmath.iv, pyinterval) work on one scalar at
a time; a branch-and-bound over thousands of boxes needs the vectorised form.
"""
from __future__ import annotations

import numpy as np

PI = np.pi


WIDEN = 2.0 ** -50
TINY = 5e-324


_COLUMNS: dict[tuple, np.ndarray] = {}


def _col(v: tuple, nd: int) -> np.ndarray:
    """(lower, upper) per-bound constants shaped to broadcast against bounds of ``nd``
    dimensions (bounds along the first axis), made once per shape."""
    got = _COLUMNS.get((v, nd))
    if got is None:
        got = _COLUMNS[v, nd] = np.array(v, float).reshape((2,) + (1,) * (nd - 1))
    return got


_WIDEN, _TINY, _NO_CLAIM = (-WIDEN, WIDEN), (-TINY, TINY), (-np.inf, np.inf)
_UNIT, _CIRCLE = (-1.0, 1.0), (-PI, PI)


def _widened(b: np.ndarray) -> np.ndarray:
    """Bounds ``b`` (lower ``b[0]``, upper ``b[1]``) moved outward by a relative WIDEN and an
    absolute TINY; NaN (inf - inf: no claim) becomes -inf below and +inf above, as does a
    lower bound of +inf or an upper one of -inf (an overflow, whose widening is inf - inf).
    Most of a certificate's time is in these few numpy calls on small arrays, each mostly
    per-call overhead: finite bounds (nearly all) take the plain way, in place."""
    t = np.abs(b)
    nd = b.ndim
    # The ufunc's own reduce: ndarray.max goes through a Python wrapper (0.95 s of the 500 kg
    # proofs' 8.9 s under cProfile).
    if not np.maximum.reduce(t, axis=None, initial=0.0) < np.inf:   # an infinite or NaN bound
        with np.errstate(invalid="ignore"):
            t = b + t * _col(_WIDEN, nd) + _col(_TINY, nd)
        return np.where(np.isnan(t), _col(_NO_CLAIM, nd), t)
    t *= _col(_WIDEN, nd)
    t += b
    t += _col(_TINY, nd)
    return t


def _pair(lo, hi) -> np.ndarray:
    """Lower and upper bounds as one array, the bounds along its first axis."""
    shape = np.shape(lo)
    if shape != np.shape(hi):
        shape = np.broadcast_shapes(shape, np.shape(hi))
    b = np.empty((2,) + shape, getattr(lo, "dtype", float))
    b[0] = lo
    b[1] = hi
    return b


def _bounds(o) -> np.ndarray:
    """Bounds of an Interval, or of a number or array of them (a point per box: the first
    axis of length 1)."""
    return o.b if isinstance(o, Interval) else np.asarray(o, float)[None]


def _aligned(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two bounds arrays with the same number of dimensions, the fewer's values given
    leading axes of length 1 after the bounds' axis (numpy broadcasts from the right, which
    would otherwise pair one's bounds with the other's boxes)."""
    d = a.ndim - b.ndim
    if d > 0:
        b = b.reshape(b.shape[:1] + (1,) * d + b.shape[1:])
    elif d < 0:
        a = a.reshape(a.shape[:1] + (1,) * -d + a.shape[1:])
    return a, b


def _hull_of(p: np.ndarray) -> np.ndarray:
    """The least and the greatest along the first axis, as bounds."""
    return _pair(np.minimum.reduce(p, axis=0), np.maximum.reduce(p, axis=0))


class Interval:
    """Bounds over boxes: ``b[0]`` the lower, ``b[1]`` the upper, one array, so that an
    operation on both bounds is one numpy call (a certificate's cost is the calls'
    overhead, not their length) while each bound stays contiguous (operations along a short
    last axis are many times slower on large arrays: measured 8x for a product of 5000)."""

    __slots__ = ("b",)
    __array_priority__ = 100     # numpy scalars on the left defer to our operators

    def __init__(self, lo, hi=None):
        lo = np.asarray(lo, float)
        self.b = _pair(lo, lo if hi is None else np.asarray(hi, float))

    @classmethod
    def _of(cls, b: np.ndarray) -> "Interval":
        iv = object.__new__(cls)
        iv.b = b
        return iv

    @staticmethod
    def of(x) -> "Interval":
        return x if isinstance(x, Interval) else Interval(x)

    @property
    def lo(self) -> np.ndarray:
        return self.b[0]

    @property
    def hi(self) -> np.ndarray:
        return self.b[1]

    def __repr__(self) -> str:
        return f"Interval({self.lo}, {self.hi})"

    # --- arithmetic ---------------------------------------------------------------------

    def __add__(self, o):
        a, c = _aligned(self.b, _bounds(o))
        return Interval._of(_widened(a + c))

    __radd__ = __add__

    def __neg__(self):
        return Interval._of(-self.b[::-1])

    def __sub__(self, o):
        a, c = _aligned(self.b, _bounds(o))
        return Interval._of(_widened(a - c[::-1]))

    def __rsub__(self, o):
        a, c = _aligned(self.b, _bounds(o))
        return Interval._of(_widened(c - a[::-1]))

    def __mul__(self, o):
        if not isinstance(o, Interval) and np.ndim(o) == 0:
            o = float(o)
            p = self.b * o
            return Interval._of(_widened(p if o >= 0 else p[::-1]))
        a, c = _aligned(self.b, _bounds(o))
        # Overflow is no error: an infinite upper bound claims nothing, and an infinite lower
        # one is widened to -inf (``_widened``: inf - inf is NaN, no claim).
        with np.errstate(invalid="ignore", over="ignore"):
            p = a[:, None] * c[None, :]
        p = p.reshape((-1,) + p.shape[2:])              # the corners' products
        b = _hull_of(p)
        if np.isnan(b[1].sum()):                        # (or an inf - inf: the same then)
            # A NaN product (0 * inf, whose bound's product is 0; max passes it on): fmin and
            # fmax skip it, and a skipped product is included as 0.
            nan = np.isnan(p).any(axis=0)
            lo, hi = np.fmin.reduce(p, axis=0), np.fmax.reduce(p, axis=0)
            b = _pair(np.where(nan, np.fmin(lo, 0.0), lo), np.where(nan, np.fmax(hi, 0.0), hi))
        return Interval._of(_widened(b))

    __rmul__ = __mul__

    def inverse(self) -> "Interval":
        """1/x; the whole line where x's range contains 0."""
        zero = (self.lo <= 0) & (self.hi >= 0)
        with np.errstate(divide="ignore", over="ignore"):
            b = _widened(1.0 / self.b[::-1])
        return Interval._of(np.where(zero, _col(_NO_CLAIM, b.ndim), b))

    def __truediv__(self, o):
        return self * Interval.of(o).inverse()

    def __rtruediv__(self, o):
        return Interval.of(o) * self.inverse()

    def square(self) -> "Interval":
        a = self.b * self.b
        lo = np.where(self.lo >= 0, a[0], np.where(self.hi <= 0, a[1], 0.0))
        return Interval._of(_widened(_pair(lo, np.maximum(a[0], a[1]))))

    def sqrt(self) -> "Interval":
        return Interval._of(_widened(np.sqrt(np.maximum(self.b, 0.0))))

    def abs(self) -> "Interval":
        lo = np.where(self.lo >= 0, self.lo, np.where(self.hi <= 0, -self.hi, 0.0))
        return Interval(lo, np.abs(self.b).max(axis=0))

    def sign(self) -> "Interval":
        return Interval._of(np.sign(self.b))

    def min(self, o):
        return Interval._of(np.minimum(*_aligned(self.b, _bounds(o))))

    def max(self, o):
        return Interval._of(np.maximum(*_aligned(self.b, _bounds(o))))

    # --- functions ----------------------------------------------------------------------

    def sin(self) -> "Interval":
        return _periodic(self.b, np.sin, PI / 2)

    def cos(self) -> "Interval":
        return _periodic(self.b, np.cos, 0.0)

    def acos(self) -> "Interval":
        return Interval._of(_widened(np.arccos(np.clip(self.b[::-1], -1, 1))))

    def clip(self, lo=-np.inf, hi=np.inf) -> "Interval":
        """The part of the interval within [lo, hi] (a point at the nearer bound where they
        do not meet: whatever condition demanded the clip refutes those boxes itself)."""
        a, lo = _aligned(self.b, _bounds(lo))
        a, hi = _aligned(a, _bounds(hi))
        c = np.clip(a, lo, hi)
        if c.shape[0] != 2:
            c = np.broadcast_to(c, (2,) + c.shape[1:]).copy()
        np.maximum(c[:1], c[1:], out=c[1:])
        return Interval._of(c)

    def hull(self, o) -> "Interval":
        a, c = _aligned(self.b, _bounds(o))
        return Interval._of(_pair(np.minimum(a[0], c[0]), np.maximum(a[1], c[-1])))


def _periodic(b, f, crest: float) -> Interval:
    """The range of sin or cos (``f``, with its maxima at ``crest`` + 2 pi k and minima half a
    turn on) over bounds ``b``: the endpoints' values, and +-1 where a crest or a trough
    lies inside (located in floating point: a crest within rounding of an end counts as
    inside, which only widens)."""
    lo, hi = b[0], b[1]
    w = hi - lo
    m = _widened(_hull_of(f(b)))
    turn = 2 * PI
    with np.errstate(invalid="ignore"):
        top = crest + turn * np.ceil((lo - crest) / turn - 1e-12) <= hi + 1e-12
        bottom = crest + PI + turn * np.ceil((lo - crest - PI) / turn - 1e-12) <= hi + 1e-12
    wide = ~np.isfinite(w) | (w >= turn)
    m = np.where(_pair(bottom | wide, top | wide), _col(_UNIT, m.ndim), m)
    return Interval._of(np.clip(m, -1.0, 1.0, out=m))


def atan2(y: Interval, x: Interval) -> Interval:
    """The range of atan2 over a box of (y, x): at its corners, unless the box touches the
    branch cut (x <= 0, y = 0) or the origin, where it is the whole circle."""
    y, x = Interval.of(y), Interval.of(x)
    yb, xb = _aligned(y.b, x.b)
    p = np.arctan2(yb[:, None], xb[None, :])
    cut = (x.lo <= 0) & (y.lo <= 0) & (y.hi >= 0)
    b = _widened(_hull_of(p.reshape((-1,) + p.shape[2:])))
    return Interval._of(np.where(cut, _col(_CIRCLE, b.ndim), b))
