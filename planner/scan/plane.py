"""The ground plane (RANSAC) and the frame it defines: z up, the ground at z = 0.

The ground is the plane, among those within ``max_tilt`` of the up direction (the world's z:
a camera pose puts the points in the world, or the points are given in it), that holds the
most points and has almost none below it: a platform's top or a crate's top is a horizontal
plane too, but the floor lies below it. The plane is then refitted to its inliers by least
squares and the points are levelled onto it with the smallest rotation (about the point of the
ground under the origin), so x and y keep their meaning.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .cloud import ScanError
from .pose import pose, transform

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class GroundSettings:
    max_tilt_rad: float = np.radians(30)
    band_m: float = 0.02            # inlier band of a candidate (the depth noise at ~3 m)
    min_share: float = 0.10         # the ground holds at least this share of the points
    max_below_share: float = 0.02   # the floor has (almost) nothing below it
    candidates: int = 200           # a floor holding half the points: 1 in 8 hits it
    sample: int = 10_000            # candidates are scored on this many points


@dataclass(frozen=True)
class Ground:
    X_GW: np.ndarray        # 4x4: world -> ground frame G (z up, ground at z = 0)
    inliers: int
    rms_m: float            # of the inliers' distances to the plane
    tilt_rad: float         # the plane's normal against the up direction before levelling
    height_m: float         # where the plane cut the up axis at the origin (before levelling)
    sigma_per_m2: float     # depth noise model of the ground's inliers: sigma = k * range^2


def find_ground(points_W: np.ndarray, rng: np.random.Generator, eyes_W: np.ndarray | None = None,
                settings: GroundSettings = GroundSettings(), name: str = "scan") -> Ground:
    """RANSAC for the ground plane of ``points_W`` (n, 3). ``eyes_W`` (n, 3), the camera each
    point was seen from (nan if unknown), gives the noise model its ranges."""
    s = settings
    n = len(points_W)
    if n < 100:
        raise ScanError(f"only {n} points: too few to find a ground plane", file=name)
    sub = points_W[rng.choice(n, min(n, s.sample), replace=False)]
    tri = sub[rng.integers(0, len(sub), (s.candidates, 3))]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    good = length > 1e-12
    normal = normal[good] / length[good, None]
    normal *= np.sign(normal[:, 2:3] + 1e-300)       # point up
    tri = tri[good]
    upright = normal[:, 2] >= np.cos(s.max_tilt_rad)
    if not upright.any():
        raise _no_ground(name, s, "no candidate plane is that level")
    normal, tri = normal[upright], tri[upright]
    d = -np.einsum("ij,ij->i", normal, tri[:, 0])
    dist = sub @ normal.T + d                          # (m, k) signed heights
    inl = (np.abs(dist) < s.band_m).sum(axis=0)
    below = (dist < -3 * s.band_m).sum(axis=0)
    ok = (below <= s.max_below_share * len(sub)) & (inl >= s.min_share * len(sub))
    if not ok.any():
        best = int(np.argmax(inl))
        raise _no_ground(name, s, f"the best level plane holds {100 * inl[best] / len(sub):.0f} %"
                         f" of the points with {100 * below[best] / len(sub):.0f} % below it")
    k = int(np.argmax(np.where(ok, inl, -1)))
    nrm, off = normal[k], d[k]
    for _ in range(3):                                 # least squares on the inliers
        h = points_W @ nrm + off
        mask = np.abs(h) < s.band_m
        inl = points_W[mask]
        c = inl.mean(axis=0)
        d = inl - c
        nrm = np.linalg.eigh(d.T @ d)[1][:, 0]        # the least-spread direction
        nrm = nrm * np.sign(nrm[2])
        off = -float(nrm @ c)
    h = points_W @ nrm + off
    mask = np.abs(h) < s.band_m
    X_GW = _levelling(nrm, off)
    sigma_k = _noise_model(points_W[mask], h[mask], None if eyes_W is None else eyes_W[mask])
    g = Ground(X_GW, int(mask.sum()), float(np.sqrt(np.mean(h[mask] ** 2))),
               float(np.arccos(np.clip(nrm[2], -1, 1))), float(-off / nrm[2]), sigma_k)
    log.info("ground: %d inliers, rms %.1f mm, tilt %.2f deg, noise %.2f mm/m^2", g.inliers,
             1e3 * g.rms_m, np.degrees(g.tilt_rad), 1e3 * g.sigma_per_m2)
    return g


def _no_ground(name: str, s: GroundSettings, why: str) -> ScanError:
    return ScanError(f"no ground plane: no plane within {np.degrees(s.max_tilt_rad):.0f}° of "
                     f"level holds {100 * s.min_share:.0f} % of the points with nothing below it"
                     f" ({why}); if the points are in a camera's frame, give its pose with "
                     "--camera", file=name)


def _levelling(nrm: np.ndarray, off: float) -> np.ndarray:
    """World -> G: rotate ``nrm`` onto +z about the ground point under the origin, then put
    the ground at z = 0."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(nrm, z)
    c = float(nrm @ z)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    R = np.eye(3) + vx + vx @ vx / (1 + c)
    p0 = np.array([0.0, 0.0, -off / nrm[2]])          # the ground under (above) the origin
    return pose(R, -R @ p0)


def _noise_model(pts: np.ndarray, h: np.ndarray, eyes: np.ndarray | None) -> float:
    """k of sigma = k * range^2 (a depth camera's noise), fitted robustly to the ground's
    residuals; 0 when the ranges are unknown."""
    if eyes is None or not np.isfinite(eyes).all():
        return 0.0
    r2 = np.sum((pts - eyes) ** 2, axis=1)
    return float(1.4826 * np.median(np.abs(h) / np.maximum(r2, 1e-6)))


def level(ground: Ground, points_W: np.ndarray) -> np.ndarray:
    return transform(ground.X_GW, points_W)
