"""``smplan scene --png``: the scan's points from above and from the side, coloured by the
object they were given to, with each fitted (or matched) object's outline drawn over them."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .scene import Found, Scene

MAX_POINTS = 60_000


def _outline(f: Found) -> np.ndarray:
    """Corner points (k, 3) in G of the object's shape."""
    s = np.array(f.size, float)
    if f.shape == "box":
        c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s / 2
    elif f.shape == "prism":
        b, h, length = s
        tri = [[-b / 2, -h / 2], [b / 2, -h / 2], [0, h / 2]]
        c = np.array([[x, y, z] for x, z in tri for y in (-length / 2, length / 2)])
    else:
        d, length = s
        a = np.linspace(0, 2 * np.pi, 33)
        ring = np.column_stack([d / 2 * np.cos(a), d / 2 * np.sin(a)])
        c = np.array([[x, y, z] for x, y in ring for z in (-length / 2, length / 2)])
    return c @ f.R_GO.T + f.p_GO


def _hull(pts2: np.ndarray) -> np.ndarray:
    try:
        h = pts2[ConvexHull(pts2).vertices]
    except (QhullError, ValueError):
        return pts2
    return np.vstack([h, h[:1]])


def draw(scene: Scene, out: Path, rng: np.random.Generator, title: str = "") -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    P, lab = scene.points_G, scene.labels
    keep = np.flatnonzero(lab != -2)
    if len(keep) > MAX_POINTS:
        # The objects' points first: a ground of 300 000 points would hide them.
        obj, grd = keep[lab[keep] >= 0], keep[lab[keep] == -1]
        n_g = max(0, MAX_POINTS - min(len(obj), MAX_POINTS // 2))
        obj = obj if len(obj) <= MAX_POINTS // 2 else rng.choice(obj, MAX_POINTS // 2, False)
        grd = grd if len(grd) <= n_g else rng.choice(grd, n_g, replace=False)
        keep = np.sort(np.concatenate([obj, grd]))
    cmap = plt.get_cmap("tab10")
    fig, axes = plt.subplots(2, 1, figsize=(9, 10.5), gridspec_kw={"height_ratios": [2.2, 1]})
    for ax, (i, j, label) in zip(axes, ((0, 1, "top (x–y)"), (0, 2, "side (x–z)"))):
        g = keep[lab[keep] == -1]
        ax.scatter(P[g, i], P[g, j], s=0.2, c="#bbbbbb", linewidths=0, rasterized=True)
        for k, f in enumerate(scene.found):
            sel = keep[lab[keep] == k]
            col = cmap(k % 10)
            ax.scatter(P[sel, i], P[sel, j], s=0.5, color=col, linewidths=0, rasterized=True)
            h = _hull(_outline(f)[:, [i, j]])
            ax.plot(h[:, 0], h[:, 1], color="k", lw=1.2)
            ax.plot(h[:, 0], h[:, 1], color=col, lw=0.6)
            if j == 1:              # names on the top view only, staggered against overlap
                tag = f.name + (" (fixed)" if f.fixed else "")
                ax.annotate(tag, (h[:, 0].max(), h[:, 1].max()), fontsize=7.5, ha="left",
                            va="bottom", xytext=(2, 2 + 9 * (k % 2)), textcoords="offset points")
        for e in scene.eyes_G:
            if np.isfinite(e).all():
                ax.plot(e[i], e[j], marker="^", color="k", ms=7)
        corners = np.vstack([_outline(f) for f in scene.found] or [np.zeros((1, 3))])
        lo, hi = corners.min(axis=0) - 0.6, corners.max(axis=0) + 0.6
        eyes = scene.eyes_G[np.isfinite(scene.eyes_G).all(axis=1)]
        if len(eyes):
            lo, hi = np.minimum(lo, eyes.min(axis=0) - 0.3), np.maximum(hi, eyes.max(axis=0) + 0.3)
        lo[2] = -0.1
        ax.set_xlim(lo[i], hi[i])
        ax.set_ylim(lo[j], hi[j])
        ax.set_aspect("equal")
        ax.set_title(label)
        ax.set_xlabel("xyz"[i] + " (m)")
        ax.set_ylabel("xyz"[j] + " (m)")
        ax.grid(alpha=0.3)
    fig.suptitle(title or "scan with the fitted objects (camera ▲)", fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
