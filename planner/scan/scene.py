"""A scan -> the objects of a scene: the pipeline of ``smplan scene``.

read and merge the scans (cloud) -> the ground plane, levelled to z = 0 (plane) -> the points
above it into clusters (cluster) -> a shape for each (fit) -> a catalog entry for each
(match) -> movable or fixed, a mass, a name. The problem file is written by ``problem``.
Deterministic: every random choice draws from the one generator made from ``seed``.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .cloud import Cloud, ScanError, merge
from .cluster import ClusterSettings, above_ground, clusters
from .fit import Fit, fit_cluster
from .match import Entry, Match, match, volume
from .plane import Ground, GroundSettings, find_ground, level
from .pose import R_to_rpy

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SceneSettings:
    ground: GroundSettings = GroundSettings()
    cluster: ClusterSettings = ClusterSettings()
    density: float | None = None        # kg/m^3 for objects the catalog does not know
    fixed_volume_m3: float = 0.15       # an unknown object at least this big cannot be moved,
    fixed_side_m: float = 1.0           # nor one with two sides this long (a wall, a platform)
    fixed: tuple[str, ...] = ()         # names the user declares fixed (or the lever's load)
    weighed: tuple[str, ...] = ()       # names whose mass the user gives (--set NAME.mass)
    max_outliers: float = 0.2           # a cluster with more points off its fit is not one object
    max_hollow: float = 0.2             # nor one whose box's seen top is this empty


@dataclass(frozen=True)
class Found:
    """One recognised object, in the levelled frame G (which the problem calls the world)."""
    name: str
    fit: Fit
    match: Match | None
    fixed: bool
    mass_kg: float | None               # None: unknown (no catalog entry, no density)
    fixed_by_size: bool = False         # unknown and too big to move (see SceneSettings)

    @property
    def shape(self) -> str:
        return self.match.entry.shape if self.match else self.fit.shape

    @property
    def size(self) -> tuple[float, ...]:
        return self.match.size if self.match else self.fit.size

    @property
    def R_GO(self) -> np.ndarray:
        return self.match.R_GO if self.match else self.fit.R_GO

    @property
    def p_GO(self) -> np.ndarray:
        return self.match.p_GO if self.match else self.fit.p_GO

    @property
    def rpy(self) -> np.ndarray:
        return R_to_rpy(self.R_GO)


@dataclass(frozen=True)
class Scene:
    cloud: Cloud
    ground: Ground
    points_G: np.ndarray
    labels: np.ndarray                  # (n,) index into ``found`` (-1 ground, -2 other)
    found: tuple[Found, ...]
    left_out: tuple[str, ...]           # warnings about objects not in the scene
    eyes_G: np.ndarray
    timings: dict = field(default_factory=dict)


def recognise(paths: list[Path], cameras: list, entries: list[Entry], seed: int = 0,
              settings: SceneSettings = SceneSettings()) -> Scene:
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    cloud = merge(paths, cameras, rng)
    t_read = time.perf_counter()
    name = ", ".join(cloud.files)
    eyes_W = cloud.eyes_W[cloud.scan_of]
    ground = find_ground(cloud.points_W, rng, eyes_W, settings.ground, name)
    P = level(ground, cloud.points_W)
    eyes_G = level(ground, np.nan_to_num(cloud.eyes_W, nan=0.0))
    eyes_G[~np.isfinite(cloud.eyes_W).all(axis=1)] = np.nan
    ranges = np.linalg.norm(P - eyes_G[cloud.scan_of], axis=1)
    known_range = np.isfinite(ranges)
    up = above_ground(P, np.where(known_range, ranges, 0.0), ground.sigma_per_m2,
                      settings.cluster)
    idx = np.flatnonzero(up)
    groups = clusters(P[idx], settings.cluster)
    t_cluster = time.perf_counter()
    if not groups:
        raise ScanError(f"no objects above the ground plane ({len(idx)} points above it, none "
                        f"in a cluster of {settings.cluster.min_points} or more)", file=name)
    labels = np.full(len(P), -2)
    labels[np.abs(P[:, 2]) < settings.ground.band_m] = -1
    fits: list[tuple[Fit, np.ndarray]] = []
    for g in groups:
        ii = idx[g]
        r = float(np.median(ranges[ii])) if known_range[ii].all() else 0.0
        fit = fit_cluster(P[ii], cloud.scan_of[ii], eyes_G, cloud.on_border[ii],
                          ground.sigma_per_m2 * r ** 2, rng, ground.sigma_per_m2)
        if fit.outliers > settings.max_outliers or fit.hollow > settings.max_hollow:
            why = (f"{100 * fit.outliers:.0f} % of its points lie off its best fit"
                   if fit.outliers > settings.max_outliers else
                   f"{100 * fit.hollow:.0f} % of its top is empty")
            raise ScanError(
                f"a cluster of {fit.n_points} points is not one object ({why}): "
                f"objects touching, or closer than "
                f"{100 * settings.cluster.gap_m:.0f} cm, merge into one cluster. Its fit: "
                + describe_fit(fit) + "; move them apart or scan from another side", file=name)
        fits.append((fit, ii))
    t_fit = time.perf_counter()
    found, left_out = _identify(fits, entries, eyes_G, settings)
    for k, f in enumerate(found):
        labels[dict((id(fit), ii) for fit, ii in fits)[id(f.fit)]] = k
    t_end = time.perf_counter()
    timings = {"read_s": t_read - t0, "ground_cluster_s": t_cluster - t_read,
               "fit_s": t_fit - t_cluster, "match_s": t_end - t_fit, "total_s": t_end - t0}
    log.info("scene: %d objects in %.2f s (%s)", len(found), timings["total_s"],
             ", ".join(f"{k} {v:.2f}" for k, v in timings.items()))
    return Scene(cloud, ground, P, labels, tuple(found), tuple(left_out), eyes_G, timings)


def _identify(fits, entries, eyes_G, s: SceneSettings) -> tuple[list[Found], list[str]]:
    raw = []
    for fit, _ in fits:
        m = match(fit, entries, eyes_G)
        size = m.size if m else fit.size
        vol = volume(m.entry.shape if m else fit.shape, size)
        big = sorted(size)[-2:]
        heavy = m is None and (vol >= s.fixed_volume_m3 or min(big) >= s.fixed_side_m)
        raw.append((fit, m, vol, heavy))
    # The order of the examples' files, which the search's choices follow (it tries objects
    # in file order): what cannot move first, then by kind, by size (volumes within 5 % are
    # one size), by position. The names count in that order, so one scan gives one file.
    raw.sort(key=lambda t: (not t[3], t[1].entry.name if t[1] else t[0].shape,
                            round(np.log(t[2]) / np.log(1.05)),
                            round(float((t[1] or t[0]).p_GO[0]), 2),
                            round(float((t[1] or t[0]).p_GO[1]), 2)))
    counts: dict[str, int] = {}
    found, left_out = [], []
    for fit, m, vol, heavy in raw:
        base = m.entry.name if m else fit.shape
        counts[base] = counts.get(base, 0) + 1
        name = f"{base}_{counts[base]}"
        if m:
            found.append(Found(name, fit, m, name in s.fixed, m.mass_kg))
            continue
        fixed = name in s.fixed or heavy
        mass = s.density * vol if s.density else None
        if mass is None and not fixed and name not in s.weighed:
            left_out.append(f"{name} ({describe_fit(fit)}) matches no catalog entry and has no "
                            f"density (--density) nor mass (--set {name}.mass=KG): left out")
            continue
        found.append(Found(name, fit, None, fixed, mass, heavy))
    return found, left_out


def describe_fit(fit: Fit) -> str:
    dims = " x ".join(f"{v:.3f}{'+' if lb else ''}" for v, lb in zip(fit.size, fit.lower_bound))
    x, y, z = fit.p_GO
    yaw = np.degrees(R_to_rpy(fit.R_GO)[2])
    return f"{fit.shape} {dims} m at ({x:.3f}, {y:.3f}, {z:.3f}), yaw {yaw:.1f}°"
