"""Poses as the scene description writes them, and the rigid motions its frames are made of.

A pose is seven numbers ``[x, y, z, qw, qx, qy, qz]``: the position of the object frame O in
the world W (m, z up) and the quaternion of R_WO, (w, x, y, z) as everywhere in smplan.
"""
from __future__ import annotations

import numpy as np

from ..core.geometry import R_to_quat, quat_to_R

# Digits kept in the page's numbers: 0.1 µm and 1e-7 of a unit quaternion, far below
# anything drawn, and it keeps the page's JSON small.
DIGITS = 7


def pose7(R: np.ndarray, p: np.ndarray) -> list[float]:
    """(3, 3) R_WO and (3,) p_WO -> ``[x, y, z, qw, qx, qy, qz]``."""
    return rounded(np.concatenate([np.asarray(p, float), R_to_quat(R)]))


def from_pose7(pose) -> tuple[np.ndarray, np.ndarray]:
    """``[x, y, z, qw, qx, qy, qz]`` -> (R_WO, p_WO)."""
    return quat_to_R(pose[3:]), np.asarray(pose[:3], float)


def plan_pose(entry: dict) -> tuple[np.ndarray, np.ndarray]:
    """(R_WO, p_WO) of a plan entry with ``position`` and ``quaternion_wxyz``."""
    return quat_to_R(entry["quaternion_wxyz"]), np.asarray(entry["position"], float)


def rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit ``axis`` (Rodrigues)."""
    e = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


def turned(R: np.ndarray, p: np.ndarray, axis, point, angle: float):
    """The pose (R, p) turned by ``angle`` about the world line through ``point`` along
    ``axis``."""
    Q = rot(axis, angle)
    c = np.asarray(point, float)
    return Q @ R, c + Q @ (np.asarray(p, float) - c)


def slerp(R0: np.ndarray, R1: np.ndarray, t: float) -> np.ndarray:
    """The rotation a fraction ``t`` of the way from R0 to R1 (the shortest arc)."""
    D = R1 @ R0.T
    angle = float(np.arccos(np.clip((np.trace(D) - 1) / 2, -1.0, 1.0)))
    if angle < 1e-9:
        return R1.copy() if t >= 1 else R0.copy()
    w = np.array([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]])
    if np.linalg.norm(w) < 1e-9:          # a half turn: the axis from D + I
        M = D + np.eye(3)
        w = M[:, int(np.argmax(np.linalg.norm(M, axis=0)))]
    return rot(w, t * angle) @ R0


def rounded(v) -> list:
    """Numbers (nested lists or arrays) rounded to ``DIGITS`` decimals, as plain floats."""
    return np.round(np.asarray(v, float), DIGITS).tolist()
