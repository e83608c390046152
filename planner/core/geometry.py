"""Rotations and poses, written once for numpy arrays and CasADi SX alike.

Conventions (stated once): world frame z up, ground at z = 0; quaternions are (w, x, y, z);
``X_WO = (R_WO, p_WO)`` is the pose of frame O in the world W, so a point ``p_O`` given in O is
``p_W = R_WO @ p_O + p_WO``.
"""
from __future__ import annotations

import casadi as ca
import numpy as np


def is_symbolic(*xs) -> bool:
    return any(isinstance(x, (ca.SX, ca.MX, ca.DM)) for x in xs)


def quat_to_R(q):
    """(4,) quaternion (w, x, y, z), not necessarily unit -> (3, 3) rotation of q/|q|."""
    if is_symbolic(q):
        w, x, y, z = q[0], q[1], q[2], q[3]
        n2 = w * w + x * x + y * y + z * z
        s = 2.0 / n2
        rows = [[1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)],
                [s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x)],
                [s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y)]]
        return ca.vertcat(*[ca.horzcat(*r) for r in rows])
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def R_to_quat(R: np.ndarray) -> np.ndarray:
    """(3, 3) rotation -> unit quaternion (w, x, y, z) with w >= 0 (one sign, for stable JSON)."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def rpy_to_R(rpy) -> np.ndarray:
    """Roll, pitch, yaw (rad) about fixed x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return Rz(y) @ Ry(p) @ Rx(r)


def Rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    """Rotation about z; symbolic when ``a`` is."""
    if is_symbolic(a):
        c, s = ca.cos(a), ca.sin(a)
        return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def R_align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A rotation taking unit vector a onto unit vector b (the shortest arc; a fixed choice
    when a = -b) -- used to put a chosen face of an object face-down on the ground."""
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    v, c = np.cross(a, b), float(a @ b)
    if c < -1 + 1e-12:
        axis = np.cross(a, [1.0, 0, 0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0, 1.0, 0])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def transform(R, p, pts_O):
    """Points (n, 3) in frame O -> world, for X_WO = (R, p). Symbolic R/p give an SX list."""
    if is_symbolic(R, p):
        return [R @ ca.DM(list(map(float, q))) + p for q in np.atleast_2d(pts_O)]
    return np.atleast_2d(pts_O) @ np.asarray(R).T + np.asarray(p).reshape(1, 3)


def cross(a, b):
    if is_symbolic(a, b):
        return ca.cross(a, b)
    a, b = np.asarray(a), np.asarray(b)
    if a.shape == (3,) and b.shape == (3,):
        # Written out: np.cross spends ~40 us per call on axis handling, and the stroke
        # takes thousands (half its time); the same products in the same order, so the
        # results are bitwise np.cross's.
        return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                         a[0] * b[1] - a[1] * b[0]])
    return np.cross(a, b)


def dot(a, b):
    return ca.dot(a, b) if is_symbolic(a, b) else float(np.dot(a, b))


def norm(v, eps: float = 0.0):
    if is_symbolic(v):
        return ca.sqrt(ca.dot(v, v) + eps * eps)
    return float(np.sqrt(np.dot(v, v) + eps * eps))


def vec(x):
    """A 3-vector usable in expressions with SX values: DM for numbers, unchanged if symbolic."""
    return x if is_symbolic(x) else ca.DM(np.asarray(x, float).reshape(3))


def climb_frame(reach: dict) -> tuple[np.ndarray, np.ndarray, float]:
    """A goal's ``reach`` (``{height, at: {x, y}, facing}``; y and facing default to 0) as the
    climb's axes in the world: ``n`` (3,), the horizontal unit direction the climb runs along,
    (cos facing, sin facing, 0); ``w`` (3,), across it (n turned a quarter turn about +z); and
    ``wall_m``, the wall plane's (the target edge's) offset along n: the plane
    ``n . p_W = wall_m`` passes through the point at and is normal to n. Entries within 1e-12
    of -1, 0 or 1 are snapped to it, so facing 0 gives exactly the world's x and y and
    ``wall_m == at.x``: a problem written before ``facing`` existed keeps its numbers to the
    bit."""
    f = float(reach.get("facing", 0.0))
    at = reach["at"]
    n = np.array([np.cos(f), np.sin(f), 0.0])
    near = np.round(n)
    n = np.where(np.abs(n - near) < 1e-12, near, n) + 0.0      # + 0.0: no negative zeros
    w = np.array([-n[1], n[0], 0.0]) + 0.0
    p = np.array([float(at["x"]), float(at.get("y", 0.0)), 0.0])
    return n, w, float(p @ n)
