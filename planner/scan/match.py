"""Matching fits against the object catalog by shape and size, and completing partial views.

A fit matches a catalog entry of its shape when every measured extent is within ``tol`` of the
entry's (in the best assignment of the entry's axes to the fit's) and every extent that is only
a lower bound is not larger than the entry's. A **stock** entry — a box given by its density
whose longest side is at least ``STOCK_RATIO`` times the next, like ``lumber_2x4`` — matches on
its cross-section alone; its length is the fit's (the seed's "a lever is at least 2 m in one
dimension"). Known objects (every size matched) go before stock; then the smaller error.

The match takes the entry's sizes and keeps the faces that were seen: along an axis with one end
face seen, the other end is put at the entry's size from it; where the fit saw neither end (an
image edge cut it) the object is completed away from the cameras.
Mesh entries are not matched (a fit has no mesh to compare).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..inputs.objects import CatalogEntry, builtin_catalog, load_entry
from .cloud import ScanError
from .fit import Fit

STOCK_RATIO = 5.0
TOL_M = 0.03                  # absolute part of the size tolerance
TOL_REL = 0.03                # and the part relative to the size


@dataclass(frozen=True)
class Entry:
    name: str
    shape: str
    size: tuple[float, ...]
    mass_kg: float | None
    density: float | None
    file: Path
    builtin: bool

    @property
    def stock(self) -> bool:
        """Sold by length: an elongated box given by its density (an entry with a mass is one
        object of exactly its size)."""
        s = sorted(self.size, reverse=True)
        return self.shape == "box" and self.mass_kg is None and s[0] >= STOCK_RATIO * s[1]


@dataclass(frozen=True)
class Match:
    entry: Entry
    size: tuple[float, ...]          # the entry's size (a stock length from the fit)
    R_GO: np.ndarray                 # in the entry's own frame
    p_GO: np.ndarray
    error_m: float                   # the largest size difference on a measured extent
    completed: tuple[str, ...]       # extents taken from the entry where the fit saw less
    runner_up: tuple[str, float] | None

    @property
    def mass_kg(self) -> float:
        if self.entry.mass_kg is not None:
            return self.entry.mass_kg
        return float(self.entry.density * _volume(self.entry.shape, self.size))


def catalog(extra: list[Path]) -> list[Entry]:
    """The built-in catalog and every entry file (or folder of them) in ``extra``."""
    entries = [_entry(e, True) for e in builtin_catalog().values()]
    for path in extra:
        if path.is_dir():
            files = sorted(path.glob("*.yaml"))
            if not files:
                raise ScanError("no *.yaml object files in this folder", file=str(path))
        elif path.is_file():
            files = [path]
        else:
            raise ScanError("catalog file not found", file=str(path))
        entries += [_entry(load_entry(f), False) for f in files]
    return entries


def _entry(e: CatalogEntry, builtin: bool) -> Entry:
    f = e.fields
    size = tuple(float(v) for v in f.get("size", ()))
    return Entry(e.name, f["shape"], size, f.get("mass"), f.get("density"), e.file, builtin)


def match(fit: Fit, entries: list[Entry], eyes_G: np.ndarray) -> Match | None:
    scored = []
    for e in entries:
        if e.shape != fit.shape or not e.size:
            continue
        best = _assign(fit, e)
        if best is not None:
            scored.append((e.stock, best[0], e.builtin, e.name, e, best[1]))
    if not scored:
        return None
    scored.sort(key=lambda t: t[:4])
    stock, err, _, _, e, perm = scored[0]
    runner = (scored[1][3], float(scored[1][1])) if len(scored) > 1 else None
    return _place(fit, e, perm, float(err), runner, eyes_G)


def _tol(size: float) -> float:
    return TOL_M + TOL_REL * size


def _assign(fit: Fit, e: Entry) -> tuple[float, tuple[int, ...]] | None:
    """The smallest largest size error over assignments of the entry's axes to the fit's
    (perm[i]: the entry axis along fit axis i), or None when none is within tolerance."""
    fs, lower = np.array(fit.size), fit.lower_bound
    perms = [tuple(range(len(fs)))] if fit.shape != "box" else itertools.permutations(range(3))
    long_axis = int(np.argmax(e.size)) if e.stock else -1
    best = None
    for perm in perms:
        worst = 0.0
        for i, j in enumerate(perm):
            want = e.size[j]
            if j == long_axis:
                if fs[i] < STOCK_RATIO * sorted(e.size)[1]:
                    worst = np.inf
                continue
            d = fs[i] - want
            err = max(d, 0.0) if lower[i] else abs(d)
            if err > _tol(want):
                worst = np.inf
                break
            worst = max(worst, err)
        if np.isfinite(worst) and (best is None or worst < best[0]):
            best = (worst, perm)
    return best


def _place(fit: Fit, e: Entry, perm: tuple[int, ...], err: float, runner, eyes_G) -> Match:
    fs = np.array(fit.size)
    size = np.array(e.size, float)
    if e.stock:
        j = int(np.argmax(e.size))
        size[j] = fs[perm.index(j)]
    R = np.zeros((3, 3))
    for i, j in enumerate(perm if fit.shape == "box" else range(3)):
        R[:, j] = fit.R_GO[:, i]
    if np.linalg.det(R) < 0:
        R[:, perm[0] if fit.shape == "box" else 0] *= -1
    p = fit.p_GO.copy()
    completed = []
    if fit.shape == "box":
        eyes = eyes_G[np.isfinite(eyes_G).all(axis=1)]
        for i in range(3):
            grow = size[perm[i]] - fs[i]
            axis = fit.R_GO[:, i]
            plus, minus = (f"{sg}{'xyz'[i]}" in fit.seen for sg in "+-")
            if i == 2:
                p[2] = fit.box.z0 + size[perm[2]] / 2
            elif plus != minus:
                # One end face seen: its plane (a mean over its points) is the best-known
                # number along this axis; the catalog's size puts the other end.
                p = p + (1.0 if minus else -1.0) * axis * grow / 2
            elif fit.lower_bound[i] and grow > 0:
                away = 1.0
                if len(eyes):
                    away = -float(np.sign(np.mean((eyes - fit.p_GO) @ axis)) or 1.0)
                p = p + away * axis * grow / 2
            if fit.lower_bound[i] and grow > 0:
                completed.append("xyz"[i])
    return Match(e, tuple(float(v) for v in size), R, p, err, tuple(completed), runner)


def _volume(shape: str, size) -> float:
    if shape == "box":
        return float(np.prod(size))
    if shape == "prism":
        return float(size[0] * size[1] / 2 * size[2])
    if shape == "cylinder":
        return float(np.pi * size[0] ** 2 / 4 * size[1])
    raise ValueError(shape)


def volume(shape: str, size) -> float:
    return _volume(shape, size)
