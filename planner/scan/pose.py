"""Rotations and camera poses for scans (numpy only, so reading a scan needs no CasADi).

Conventions as in the rest of smplan: world frame z up, ground at z = 0, quaternions
(w, x, y, z), ``X_WC`` the pose of frame C in W as a 4x4 matrix, ``p_W = R_WC p_C + p_WC``.
A camera's points are in its optical frame C: x right, y down, z forward (the depth axis).
"""
from __future__ import annotations

import numpy as np


def rpy_to_R(rpy) -> np.ndarray:
    """Roll, pitch, yaw (rad, fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll))."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def R_to_rpy(R: np.ndarray) -> np.ndarray:
    """The inverse of ``rpy_to_R``; pitch in [-pi/2, pi/2]."""
    R = np.asarray(R, float)
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(abs(pitch) - np.pi / 2) < 1e-9:      # gimbal lock: put everything into yaw
        return np.array([0.0, pitch, float(np.arctan2(-R[0, 1], R[1, 1]))])
    return np.array([float(np.arctan2(R[2, 1], R[2, 2])), pitch,
                     float(np.arctan2(R[1, 0], R[0, 0]))])


def quat_to_R(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def R_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) with w >= 0."""
    R = np.asarray(R, float)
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
    q = np.array(q) / np.linalg.norm(q)
    return -q if q[0] < 0 else q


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
