"""Fitting one cluster: an upright box, or a prism or a cylinder where one fits better.

Objects lie on a face (the ground's or another object's), so every fit is upright: a yaw, a
footprint and a height. The box starts as the minimum-area rectangle of the footprint (the
minimum-volume box of an upright object), then is refined on the points: each point is given to
the nearest face that a camera could see, each face's plane is re-estimated from its points (a
trimmed mean: depth noise is zero-mean), the yaw from the side faces' directions; five rounds.
A prism (on its base, ridge up) or a cylinder (lying or standing) is tried from the box and
kept when its points sit clearly closer to it.

A depth camera sees two or three faces of a box. An extent is only a **lower bound** when no
seen face spans it and its two end faces are not both seen (a wall's thickness), or when the
object runs off the edge of an image (the scan's field of view cuts it). The matcher completes
such extents from the catalog.

Frames: G is the levelled scene frame (z up, ground at z = 0); a fit's object frame O is the
smplan convention for its shape (centre of the bounding box; a box's x axis is the footprint
axis nearest the scene's x, its yaw in (-45°, 45°]).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from . import sdf
from .sdf import local as _local
from .shapes import Shape, candidates

FACES = ("+x", "-x", "+y", "-y", "+z")
MIN_FACE_POINTS = 25
ROUNDS = 5
ON_GROUND_M = 0.05          # a cluster whose lowest points are this low rests on the ground
BETTER = 0.7                # a prism or cylinder must cut the box's RMS distance by this factor
REFINE_POINTS = 1500
THIN_M = 0.02               # two opposite faces closer than this are one surface
GRID = 4                    # a seen face's points cover half the cells of this grid on it


@dataclass(frozen=True)
class Fit:
    shape: str                        # box | prism | cylinder
    size: tuple[float, ...]           # smplan's size of that shape, in O
    R_GO: np.ndarray
    p_GO: np.ndarray
    lower_bound: tuple[bool, ...]     # per size entry: only a lower bound
    seen: tuple[str, ...]             # box faces (in the box frame) with points on them
    n_points: int
    rms_m: float                      # points to the fitted surface (the nearest 95 %)
    outliers: float                   # share of points far from the surface
    hollow: float                     # share of a seen top's cells with no point on them
    box: "BoxFit" = field(repr=False)
    alternatives: dict = field(default_factory=dict)   # shape -> rms_m of the others tried


@dataclass(frozen=True)
class BoxFit:
    centre_xy: np.ndarray
    yaw: float
    half: np.ndarray                  # (2,) half extents along the box's x, y
    z0: float
    z1: float
    on_ground: bool
    seen: tuple[str, ...]
    lower: tuple[bool, bool, bool]
    raw: tuple = ()                   # the first guess: yaw, centre, half extents, top

    @property
    def size(self) -> np.ndarray:
        return np.array([2 * self.half[0], 2 * self.half[1], self.z1 - self.z0])

    @property
    def R(self) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    @property
    def centre(self) -> np.ndarray:
        return np.array([*self.centre_xy, (self.z0 + self.z1) / 2])


def fit_cluster(pts: np.ndarray, scan: np.ndarray, eyes: np.ndarray, border: np.ndarray,
                sigma_m: float, rng: np.random.Generator, noise_k: float = 0.0) -> Fit:
    """pts (n, 3) in G; scan (n,): which scan each point is from; eyes (k, 3): each scan's
    camera position in G (nan: unknown); border (n,): points at their image's edge; sigma_m:
    the depth noise at the cluster's range (0: unknown); noise_k: the depth camera's noise
    model, sigma = noise_k * range^2 (0: unknown)."""
    box = fit_box(pts, scan, eyes, border, sigma_m, noise_k)
    sub = pts if len(pts) <= REFINE_POINTS else pts[rng.choice(len(pts), REFINE_POINTS,
                                                               replace=False)]
    scale = max(sigma_m, 0.002)
    box_rms = _rms(sdf.box(_local(sub, box.R, box.centre), box.size))
    tried = {"box": box_rms}
    best = None
    for cand in candidates(*box.raw, box.z0):
        rms0 = _rms(cand.distance(sub))
        if best is None or rms0 < best[1]:
            best = (cand, rms0)
    if box_rms > 1.5 * scale:
        cand = best[0].refined(sub, scale)
        rms = _rms(cand.distance(sub))
        tried[cand.shape] = rms
        if rms < BETTER * box_rms:
            return _finish(cand, pts, box, tried, scale)
    return _finish(Shape("box", box.yaw, box.centre_xy, box.size, box.z0, 2), pts, box, tried,
                   scale)


def fit_box(pts: np.ndarray, scan: np.ndarray, eyes_all: np.ndarray, border: np.ndarray,
            sigma_m: float = 0.0, noise_k: float = 0.0) -> BoxFit:
    xy, z = pts[:, :2], pts[:, 2]
    eyes = eyes_all[np.unique(scan)]
    eyes = eyes[np.isfinite(eyes).all(axis=1)]
    yaw, centre, half = _min_area_rect(xy)
    raw = (yaw, centre.copy(), half.copy())
    z_lo = float(np.quantile(z, 0.01))
    on_ground = z_lo < ON_GROUND_M
    z0 = 0.0 if on_ground else z_lo
    top = float(np.quantile(z, 0.995))
    n_min = max(MIN_FACE_POINTS, int(0.01 * len(pts)))
    counts = np.zeros(5, int)
    for _ in range(ROUNDS):
        R2 = _R2(yaw)
        q = (xy - centre) @ R2                       # box-frame x, y
        offs = np.array([half[0], -half[0], half[1], -half[1], top])
        coord = np.column_stack([q[:, 0], q[:, 0], q[:, 1], q[:, 1], z])
        allowed = _facing(eyes, R2, centre, half, z0, top)
        dist = np.abs(coord - offs)
        dist[:, ~allowed] = np.inf
        face = np.argmin(dist, axis=1)
        new = offs.copy()
        counts = np.bincount(face, minlength=5)
        counts[~_spread(q, z, face, half, z_lo, top)] = 0
        on_face = np.zeros(len(pts), bool)
        for f in range(5):
            if counts[f] >= n_min:
                new[f], inl = _trimmed_mean(coord[face == f, f])
                on_face[np.flatnonzero(face == f)[inl]] = True
        for f in range(5):
            if counts[f] < n_min:
                # Not seen: the extreme of the points on the faces that span this extent
                # (a top face runs to its far edges), not of every point (ground noise).
                span = on_face & (face // 2 != f // 2) if f < 4 else on_face
                c = coord[span if span.sum() >= n_min else slice(None), f]
                sign = 1.0 if f in (0, 2, 4) else -1.0
                new[f] = sign * _far_edge(sign * c, _sigma_along(f, R2, eyes, centre, half, top,
                                                                 sigma_m, noise_k))
        yaw += _yaw_correction(q, face, counts, n_min, half)
        top = new[4]
        shift = R2 @ np.array([(new[0] + new[1]) / 2, (new[2] + new[3]) / 2])
        centre = centre + shift
        half = np.array([(new[0] - new[1]) / 2, (new[2] - new[3]) / 2])
    loop_yaw = yaw
    yaw, half = _canonical(yaw, half)
    seen = _seen_names(counts >= n_min, loop_yaw, yaw)
    box = BoxFit(centre, yaw, half, z0, top, on_ground, seen, (False, False, False))
    raw_yaw, raw_half = _canonical(raw[0], raw[2])
    return BoxFit(centre, yaw, half, z0, top, on_ground, seen,
                  _lower_bounds(box, pts, scan, border),
                  (raw_yaw, raw[1], raw_half, float(np.quantile(z, 0.995))))


def _spread(q: np.ndarray, z: np.ndarray, face: np.ndarray, half: np.ndarray,
            z0: float, top: float) -> np.ndarray:
    """Which faces' points cover the face: at least half the cells of a 4 x 4 grid on it (a
    side face from the lowest point seen, the top of the ground's noise band). The strips along
    the edges of its neighbours that noise put nearer this face cover an L."""
    ok = np.zeros(5, bool)
    for f in range(5):
        sel = face == f
        if sel.sum() < 2 * GRID ** 2 // 2:
            continue
        if f < 4:
            k = 1 if f < 2 else 0
            u = (q[sel, k] + half[k]) / max(2 * half[k], 1e-6)
            v = (z[sel] - z0) / max(top - z0, 1e-6)
        else:
            u = (q[sel, 0] + half[0]) / max(2 * half[0], 1e-6)
            v = (q[sel, 1] + half[1]) / max(2 * half[1], 1e-6)
        cell = np.clip((u * GRID).astype(int), 0, GRID - 1) * GRID + np.clip(
            (v * GRID).astype(int), 0, GRID - 1)
        ok[f] = np.sum(np.bincount(cell, minlength=GRID ** 2) >= 2) >= GRID ** 2 // 2
    return ok


def _far_edge(c: np.ndarray, sigma: float) -> float:
    """Where a face's points end along c, the points blurred by noise of deviation sigma
    along c: past the true edge of a uniform density rho lie rho * sigma / sqrt(2 pi) points."""
    q20, q80 = np.quantile(c, [0.2, 0.8])
    rho = 0.6 * len(c) / max(q80 - q20, 1e-6)
    beyond = rho * sigma / np.sqrt(2 * np.pi)
    k = int(np.clip(round(beyond), 0, len(c) - 1))
    return float(np.sort(c)[len(c) - 1 - k])


def _sigma_along(f: int, R2: np.ndarray, eyes: np.ndarray, centre: np.ndarray, half,
                 top: float, sigma_m: float, noise_k: float) -> float:
    """The depth noise's deviation along face f's normal at that face's edge on the top, from
    the nearest camera: the noise runs along its rays and grows with its range squared."""
    if (sigma_m <= 0 and noise_k <= 0) or len(eyes) == 0:
        return 0.0
    axis = np.array([*R2[:, f // 2], 0.0]) if f < 4 else np.array([0.0, 0.0, 1.0])
    at = np.array([*centre, top])
    if f < 4:
        at += axis * half[f // 2] * (1 if f % 2 == 0 else -1)
    view = at - eyes
    rng2 = np.sum(view ** 2, axis=1)
    near = int(np.argmin(rng2))
    sigma = noise_k * rng2[near] if noise_k > 0 else sigma_m
    return float(sigma * abs(view[near] @ axis) / np.sqrt(rng2[near]))


def _R2(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _min_area_rect(xy: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Yaw, centre and half extents of the smallest rectangle around the points."""
    try:
        hull = xy[ConvexHull(xy).vertices]
    except (QhullError, ValueError):
        hull = xy
    edges = np.diff(np.vstack([hull, hull[:1]]), axis=0)
    angles = np.unique(np.mod(np.arctan2(edges[:, 1], edges[:, 0]), np.pi / 2))
    best = None
    for a in angles:
        q = hull @ _R2(a)
        lo, hi = q.min(axis=0), q.max(axis=0)
        area = float(np.prod(hi - lo))
        if best is None or area < best[0]:
            best = (area, a, lo, hi)
    _, a, lo, hi = best
    return float(a), _R2(a) @ ((lo + hi) / 2), (hi - lo) / 2


def _facing(eyes: np.ndarray, R2: np.ndarray, centre, half, z0: float, top: float) -> np.ndarray:
    """Which of the faces +x -x +y -y +z some camera looks at (all, with no camera known)."""
    if len(eyes) == 0:
        return np.ones(5, bool)
    n = np.array([[*R2[:, 0], 0], [*-R2[:, 0], 0], [*R2[:, 1], 0], [*-R2[:, 1], 0], [0, 0, 1]])
    zc = (z0 + top) / 2
    c = np.array([[*(centre + R2[:, 0] * half[0]), zc], [*(centre - R2[:, 0] * half[0]), zc],
                  [*(centre + R2[:, 1] * half[1]), zc], [*(centre - R2[:, 1] * half[1]), zc],
                  [*centre, top]])
    look = np.einsum("fk,efk->ef", n, eyes[:, None, :] - c[None])
    return (look > 0).any(axis=0)


def _trimmed_mean(c: np.ndarray) -> tuple[float, np.ndarray]:
    """The mean of the values within 3 robust deviations of their median, and which."""
    med = float(np.median(c))
    mad = 1.4826 * float(np.median(np.abs(c - med))) + 1e-6
    keep = np.abs(c - med) < 3 * mad
    return (float(c[keep].mean()) if keep.any() else med), keep


def _yaw_correction(q: np.ndarray, face: np.ndarray, counts: np.ndarray, n_min: int,
                    half: np.ndarray) -> float:
    """The weighted mean angle of the side faces' point lines against the box's axes; with no
    side face seen, the principal axis of an elongated top (a plank seen from above)."""
    num = den = 0.0
    for f in range(4):
        if counts[f] < n_min:
            continue
        p = q[face == f]
        along = 1 if f < 2 else 0                    # +-x faces run along y, +-y along x
        spread = np.ptp(p[:, along])
        if spread < 0.05:
            continue
        d = p - p.mean(axis=0)
        cov = d.T @ d
        w, v = np.linalg.eigh(cov)
        t = v[:, 1]
        ang = np.arctan2(t[1], t[0]) - (np.pi / 2 if along == 1 else 0.0)
        ang = (ang + np.pi / 2) % np.pi - np.pi / 2    # a line: modulo pi
        if abs(ang) > np.pi / 8:
            continue
        weight = len(p) * spread ** 2
        num += weight * ang
        den += weight
    if den:
        return num / den
    top = q[face == 4]
    if counts[4] < n_min or max(half) < 3 * min(half):
        return 0.0
    d = top - top.mean(axis=0)
    t = np.linalg.eigh(d.T @ d)[1][:, 1]
    ang = np.arctan2(t[1], t[0]) - (0.0 if half[0] >= half[1] else np.pi / 2)
    return float((ang + np.pi / 2) % np.pi - np.pi / 2)


def _canonical(yaw: float, half: np.ndarray) -> tuple[float, np.ndarray]:
    """The same rectangle with its yaw in (-45°, 45°]."""
    while yaw > np.pi / 4:
        yaw -= np.pi / 2
        half = half[::-1].copy()
    while yaw <= -np.pi / 4:
        yaw += np.pi / 2
        half = half[::-1].copy()
    return float(yaw), half


_SIDE_NORMALS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])


def _seen_names(seen: np.ndarray, yaw_from: float, yaw_to: float) -> tuple[str, ...]:
    """Names in the final box frame of the faces seen in the fitting loop's frame."""
    out = []
    for f in range(4):
        if seen[f]:
            n = _R2(yaw_to).T @ _R2(yaw_from) @ _SIDE_NORMALS[f]
            k = int(np.argmax(np.abs(n)))
            out.append(("+" if n[k] > 0 else "-") + "xy"[k])
    if seen[4]:
        out.append("+z")
    return tuple(sorted(out))


def _lower_bounds(box: BoxFit, pts: np.ndarray, scan: np.ndarray,
                  border: np.ndarray) -> tuple[bool, bool, bool]:
    """Per box axis: is the extent only a lower bound? (See the module's docstring.)"""
    seen = set(box.seen)
    spans = {0: {"+y", "-y", "+z"}, 1: {"+x", "-x", "+z"}, 2: {"+x", "-x", "+y", "-y"}}
    lower = []
    q = _local(pts, box.R, box.centre)
    for k, ax in enumerate("xyz"):
        # Both end faces seen, but closer than the noise: one surface seen from one side.
        both = {f"+{ax}", f"-{ax}"} <= seen and (k == 2 or 2 * box.half[k] > THIN_M)
        low = not (both or (spans[k] & seen)) if k < 2 else not box.on_ground
        if k == 2 and box.on_ground:
            low = low or _cut(q[:, 2], scan, border, box.z1 - box.z0, top_only=True)
        elif k < 2:
            low = low or _cut(q[:, k], scan, border, 2 * box.half[k])
        lower.append(bool(low))
    return tuple(lower)


def _cut(c: np.ndarray, scan: np.ndarray, border: np.ndarray, extent: float,
         top_only: bool = False) -> bool:
    """Does the object run out of view at an end of this extent: image-edge points there, and
    no scan that sees that end away from its image's edge?"""
    if border.sum() < 10:
        return False
    near = 0.03 + 0.02 * extent
    ends = [c > c.max() - near] + ([] if top_only else [c < c.min() + near])
    for end in ends:
        cut = False
        for s in np.unique(scan[end]):
            here = end & (scan == s)
            n_border = int(np.sum(here & border))
            enough = max(10, 0.05 * here.sum())
            if here.sum() >= 10 and n_border < enough:
                cut = False
                break
            cut = cut or n_border >= enough
        if cut:
            return True
    return False


def _rms(d: np.ndarray) -> float:
    """RMS of the nearest 95 % of the distances: a few stray points do not decide a shape."""
    a = np.sort(np.abs(d))[: max(1, int(0.95 * len(d)))]
    return float(np.sqrt(np.mean(a ** 2)))


def _finish(m: Shape, pts: np.ndarray, box: BoxFit, tried: dict, scale: float) -> Fit:
    R, p = m.frame()
    d = np.abs(m.distance(pts))
    far = float(np.mean(d > max(3 * scale, 0.02)))
    if m.shape == "box":
        lower = box.lower
    elif m.shape == "prism":            # base, height, length: the box's extents they came from
        lower = ((box.lower[1], box.lower[2], box.lower[0]) if m.axis == 0
                 else (box.lower[0], box.lower[2], box.lower[1]))
    else:
        lower = ((box.lower[1] or box.lower[2], box.lower[m.axis]) if m.axis < 2
                 else (box.lower[0] or box.lower[1], box.lower[2]))
    return Fit(m.shape, tuple(float(v) for v in m.dims), R, p, lower, box.seen, len(pts),
               _rms(d), far, _hollow(box, pts) if m.shape == "box" else 0.0, box,
               {k: v for k, v in tried.items() if k != m.shape})


def _hollow(box: BoxFit, pts: np.ndarray) -> float:
    """The share of an 8 x 8 grid on a seen top with no point: two boxes in an L fit one box
    whose top misses a corner (a merged cluster the side faces may not show)."""
    if "+z" not in box.seen:
        return 0.0
    h = box.z1 - box.z0
    q = _local(pts[pts[:, 2] > box.z1 - max(0.02, 0.1 * h)], box.R, box.centre)
    n = 8
    u = np.clip(((q[:, 0] / (2 * box.half[0]) + 0.5) * n).astype(int), 0, n - 1)
    v = np.clip(((q[:, 1] / (2 * box.half[1]) + 0.5) * n).astype(int), 0, n - 1)
    return float(np.mean(np.bincount(u * n + v, minlength=n * n) == 0))
