"""Camera poses for scans, and roll-pitch-yaw back from a rotation. The rotations
themselves (``rpy_to_R``, ``quat_to_R``, ``R_to_quat``) are the package's own
(``core.geometry``), re-exported here for the scan modules.

Conventions as in the rest of smplan: world frame z up, ground at z = 0, quaternions
(w, x, y, z), ``X_WC`` the pose of frame C in W as a 4x4 matrix, ``p_W = R_WC p_C + p_WC``.
A camera's points are in its optical frame C: x right, y down, z forward (the depth axis).
"""
from __future__ import annotations

import numpy as np

from ..core.geometry import R_to_quat, quat_to_R, rpy_to_R

__all__ = ["R_to_quat", "R_to_rpy", "look_at", "pose", "quat_to_R", "rpy_to_R", "transform"]


def R_to_rpy(R: np.ndarray) -> np.ndarray:
    """The inverse of ``rpy_to_R``; pitch in [-pi/2, pi/2]."""
    R = np.asarray(R, float)
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(abs(pitch) - np.pi / 2) < 1e-9:      # gimbal lock: put everything into yaw
        return np.array([0.0, pitch, float(np.arctan2(-R[0, 1], R[1, 1]))])
    return np.array([float(np.arctan2(R[2, 1], R[2, 2])), pitch,
                     float(np.arctan2(R[1, 0], R[0, 0]))])


def pose(R: np.ndarray, p) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, p
    return X


def look_at(eye_W, target_W) -> np.ndarray:
    """X_WC of a camera at ``eye_W`` looking at ``target_W``, image rows level (no roll)."""
    eye, target = np.asarray(eye_W, float), np.asarray(target_W, float)
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-9:                # looking straight down: image x along world x
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    return pose(np.column_stack([x, np.cross(z, x), z]), eye)


def transform(X: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Points (n, 3) through the 4x4 pose X."""
    return p @ X[:3, :3].T + X[:3, 3]
