"""Interval arithmetic over arrays of boxes, rounded outward: the enclosures a certificate of
infeasibility (``certify``) is built from.

An ``Interval`` holds lower and upper bounds as numpy arrays (one entry per box); every
operation returns bounds that contain every value the exact operation takes over the inputs'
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


def _down(x):
    return _widened(x, -1.0)


def _up(x):
    return _widened(x, 1.0)


def _widened(x, way: float):
    """x moved outward by a relative WIDEN and an absolute TINY, down (way -1) or up (+1);
    NaN (inf - inf: no claim) becomes -inf or +inf. Most of a certificate's time is here: on
    arrays in place, one temporary (measured on the 400 kg example's proofs: 5.3 of 9.7 s
    under cProfile with three temporaries and np.where); numbers (0-d) the plain way."""
    t = np.abs(x)
    with np.errstate(invalid="ignore"):
        if not isinstance(t, np.ndarray):
            x = x + way * t * WIDEN + way * TINY
            return np.where(np.isnan(x), way * np.inf, x)
        t *= way * WIDEN
        np.add(x, t, out=t)
    t += way * TINY
    np.copyto(t, way * np.inf, where=np.isnan(t))
    return t


class Interval:
    __slots__ = ("lo", "hi")
    __array_priority__ = 100     # numpy scalars on the left defer to our operators

    def __init__(self, lo, hi=None):
        lo = np.asarray(lo, float)
        self.lo = lo
        self.hi = lo if hi is None else np.asarray(hi, float)

    @staticmethod
    def of(x) -> "Interval":
        return x if isinstance(x, Interval) else Interval(x)

    def __repr__(self) -> str:
        return f"Interval({self.lo}, {self.hi})"

    # --- arithmetic ---------------------------------------------------------------------

    def __add__(self, o):
        o = Interval.of(o)
        return Interval(_down(self.lo + o.lo), _up(self.hi + o.hi))

    __radd__ = __add__

    def __neg__(self):
        return Interval(-self.hi, -self.lo)

    def __sub__(self, o):
        o = Interval.of(o)
        return Interval(_down(self.lo - o.hi), _up(self.hi - o.lo))

    def __rsub__(self, o):
        return Interval.of(o) - self

    def __mul__(self, o):
        if not isinstance(o, Interval) and np.ndim(o) == 0:
            o = float(o)
            lo, hi = (self.lo * o, self.hi * o) if o >= 0 else (self.hi * o, self.lo * o)
            return Interval(_down(lo), _up(hi))
        o = Interval.of(o)
        # Overflow is no error: an infinite upper bound claims nothing, and an infinite lower
        # one is widened to -inf (``_widened``: inf - inf is NaN, no claim).
        with np.errstate(invalid="ignore", over="ignore"):
            a, b, c, d = self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi
        lo = np.minimum(np.minimum(a, b), np.minimum(c, d))
        hi = np.maximum(np.maximum(a, b), np.maximum(c, d))
        if np.isnan(lo).any():
            # A NaN product (0 * inf, whose bound's product is 0; np.minimum passes it on):
            # fmin/fmax skip it, and a skipped product is included as 0.
            lo = np.fmin(np.fmin(a, b), np.fmin(c, d))
            hi = np.fmax(np.fmax(a, b), np.fmax(c, d))
            nan = np.isnan(a) | np.isnan(b) | np.isnan(c) | np.isnan(d)
            lo = np.where(nan, np.fmin(lo, 0.0), lo)
            hi = np.where(nan, np.fmax(hi, 0.0), hi)
        return Interval(_down(lo), _up(hi))

    __rmul__ = __mul__

    def inverse(self) -> "Interval":
        """1/x; the whole line where x's range contains 0."""
        zero = (self.lo <= 0) & (self.hi >= 0)
        with np.errstate(divide="ignore", over="ignore"):
            lo, hi = _down(1.0 / self.hi), _up(1.0 / self.lo)
        return Interval(np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi))

    def __truediv__(self, o):
        return self * Interval.of(o).inverse()

    def __rtruediv__(self, o):
        return Interval.of(o) * self.inverse()

    def square(self) -> "Interval":
        a, b = self.lo * self.lo, self.hi * self.hi
        lo = np.where(self.lo >= 0, a, np.where(self.hi <= 0, b, 0.0))
        return Interval(_down(lo), _up(np.maximum(a, b)))

    def sqrt(self) -> "Interval":
        return Interval(_down(np.sqrt(np.maximum(self.lo, 0.0))),
                        _up(np.sqrt(np.maximum(self.hi, 0.0))))

    def abs(self) -> "Interval":
        lo = np.where(self.lo >= 0, self.lo, np.where(self.hi <= 0, -self.hi, 0.0))
        return Interval(lo, np.maximum(np.abs(self.lo), np.abs(self.hi)))

    def sign(self) -> "Interval":
        return Interval(np.sign(self.lo), np.sign(self.hi))

    def min(self, o):
        o = Interval.of(o)
        return Interval(np.minimum(self.lo, o.lo), np.minimum(self.hi, o.hi))

    def max(self, o):
        o = Interval.of(o)
        return Interval(np.maximum(self.lo, o.lo), np.maximum(self.hi, o.hi))

    # --- functions ----------------------------------------------------------------------

    def sin(self) -> "Interval":
        return _periodic(self.lo, self.hi, np.sin, PI / 2)

    def cos(self) -> "Interval":
        return _periodic(self.lo, self.hi, np.cos, 0.0)

    def acos(self) -> "Interval":
        return Interval(_down(np.arccos(np.clip(self.hi, -1, 1))),
                        _up(np.arccos(np.clip(self.lo, -1, 1))))

    def clip(self, lo=-np.inf, hi=np.inf) -> "Interval":
        """The part of the interval within [lo, hi] (a point at the nearer bound where they
        do not meet: whatever condition demanded the clip refutes those boxes itself)."""
        a = np.clip(self.lo, lo, hi)
        b = np.clip(self.hi, lo, hi)
        return Interval(a, np.maximum(a, b))

    def hull(self, o) -> "Interval":
        o = Interval.of(o)
        return Interval(np.minimum(self.lo, o.lo), np.maximum(self.hi, o.hi))


def _periodic(lo, hi, f, crest: float) -> Interval:
    """The range of sin or cos (``f``, with its maxima at ``crest`` + 2 pi k and minima half a
    turn on) over [lo, hi]: the endpoints' values, and +-1 where a crest or a trough lies
    inside (located in floating point: a crest within rounding of an end counts as inside,
    which only widens)."""
    w = hi - lo
    a, b = f(lo), f(hi)
    mn, mx = np.minimum(a, b), np.maximum(a, b)
    turn = 2 * PI
    with np.errstate(invalid="ignore"):
        top = crest + turn * np.ceil((lo - crest) / turn - 1e-12) <= hi + 1e-12
        bottom = crest + PI + turn * np.ceil((lo - crest - PI) / turn - 1e-12) <= hi + 1e-12
    wide = ~np.isfinite(w) | (w >= turn)
    mx = np.where(top | wide, 1.0, _up(mx))
    mn = np.where(bottom | wide, -1.0, _down(mn))
    return Interval(np.maximum(mn, -1.0), np.minimum(mx, 1.0))


def atan2(y: Interval, x: Interval) -> Interval:
    """The range of atan2 over a box of (y, x): at its corners, unless the box touches the
    branch cut (x <= 0, y = 0) or the origin, where it is the whole circle."""
    y, x = Interval.of(y), Interval.of(x)
    a, b = np.arctan2(y.lo, x.lo), np.arctan2(y.lo, x.hi)
    c, d = np.arctan2(y.hi, x.lo), np.arctan2(y.hi, x.hi)
    cut = (x.lo <= 0) & (y.lo <= 0) & (y.hi >= 0)
    return Interval(np.where(cut, -PI, _down(np.minimum(np.minimum(a, b), np.minimum(c, d)))),
                    np.where(cut, PI, _up(np.maximum(np.maximum(a, b), np.maximum(c, d)))))
