"""Signed distances (m) of points to smplan's shapes in their own frames: negative inside.

Shapes and frames as in ``planner.inputs.catalog``: a box of extents ``size`` centred at the origin; a
prism whose isosceles triangle (base along x, apex up along z) is extruded along y, centred on
its bounding box; a cylinder of ``[diameter, length]`` along z. Used to judge and refine fits.
"""
from __future__ import annotations

import numpy as np


def local(p: np.ndarray, R: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Points (n, 3) into the frame (R, centre): q = R^T (p - centre)."""
    return (p - centre) @ R


def box(q: np.ndarray, size) -> np.ndarray:
    d = np.abs(q) - np.asarray(size) / 2
    return np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)


def _extrude(d2: np.ndarray, along: np.ndarray, half_length: float) -> np.ndarray:
    w = np.column_stack([d2, np.abs(along) - half_length])
    return np.linalg.norm(np.maximum(w, 0.0), axis=1) + np.minimum(w.max(axis=1), 0.0)


def prism(q: np.ndarray, size) -> np.ndarray:
    base, height, length = size
    tri = np.array([[-base / 2, -height / 2], [base / 2, -height / 2], [0.0, height / 2]])
    return _extrude(_polygon(q[:, [0, 2]], tri), q[:, 1], length / 2)


def cylinder(q: np.ndarray, size) -> np.ndarray:
    diameter, length = size
    return _extrude(np.linalg.norm(q[:, :2], axis=1) - diameter / 2, q[:, 2], length / 2)


def _polygon(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance of 2-D points to a convex counter-clockwise polygon."""
    d = np.full(len(p), np.inf)
    inside = np.ones(len(p), bool)
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        e = b - a
        t = np.clip(((p - a) @ e) / (e @ e), 0.0, 1.0)
        d = np.minimum(d, np.linalg.norm(p - a - t[:, None] * e, axis=1))
        inside &= (e[0] * (p[:, 1] - a[1]) - e[1] * (p[:, 0] - a[0])) >= 0
    return np.where(inside, -d, d)
