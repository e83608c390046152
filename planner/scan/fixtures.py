"""Scans rendered from the example problems, and how far a recovered scene is from the
original: the shared fixture of ``tests/test_scan.py`` and ``benchmarks/scan_*.py``."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..inputs.problem import Problem, SceneObject
from .cloud import write_pcd
from .pose import look_at
from .render import VIEWS, Camera, render

# Crates of the two-step stairs as a user's catalog entry would give them, and the seed's two
# 10 kg planks (the built-in lumber_2x4 weighs a plank by its density).
USER_OBJECTS = {
    "crate_600x500x300": "shape: box\nsize: [0.6, 0.5, 0.3]\nmass: 10\n",
    "plank_1_7": "shape: box\nsize: [1.7, 0.089, 0.038]\nmass: 10\n",
    "plank_2_5": "shape: box\nsize: [2.5, 0.089, 0.038]\nmass: 10\n",
}
# The 100 kg lever's load as a known object (the seed's planner knows its load's mesh).
LOAD_100KG = {"load_100kg": "shape: box\nsize: [0.4, 0.5, 0.9]\nmass: 100\n"}


def write_user_catalog(folder: Path, extra: dict | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name, body in {**USER_OBJECTS, **(extra or {})}.items():
        (folder / f"{name}.yaml").write_text(f"smplan_object: 1\nname: {name}\n{body}")
    return folder


def render_example(problem: Problem, example: str, folder: Path, seed: int = 0,
                   scale: float = 1.0) -> list[Path]:
    """One PCD per camera pose of ``VIEWS[example]`` (points in the camera frame, the pose in
    VIEWPOINT)."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for k, (eye, target) in enumerate(VIEWS[example]):
        X_WC = look_at(eye, target)
        r = render(problem, X_WC, rng, Camera().scaled(scale))
        out.append(write_pcd(folder / f"{example}_{k}.pcd", r.points_C, X_WC))
    return out


@dataclass(frozen=True)
class ObjectError:
    original: str
    recovered: str
    extents_m: np.ndarray       # |world extents recovered - original| per world axis
    position_m: float           # centre distance
    yaw_deg: float              # modulo the box's quarter turns
    near_face_m: float          # distance of the face towards the cameras (-x), for walls


def world_extents(o: SceneObject) -> np.ndarray:
    return np.abs(o.R_WO) @ np.array(o.body.extents_m)


def yaw_of(R: np.ndarray) -> float:
    """The heading of the object's most horizontal axis, modulo 90° (deg)."""
    k = int(np.argmin(np.abs(R[2, :])))
    return float(np.degrees(np.arctan2(R[1, k], R[0, k])) % 90.0)


def compare(original: Problem, recovered: Problem) -> list[ObjectError]:
    """Each original object with a pose against the recovered object nearest to it."""
    out = []
    rec = [o for o in recovered.objects if o.p_WO is not None]
    for o in original.objects:
        if o.p_WO is None:
            continue
        r = min(rec, key=lambda c: float(np.linalg.norm(c.p_WO - o.p_WO)))
        dyaw = abs(yaw_of(r.R_WO) - yaw_of(o.R_WO))
        e_o, e_r = world_extents(o), world_extents(r)
        out.append(ObjectError(o.name, r.name, np.abs(e_r - e_o),
                               float(np.linalg.norm(r.p_WO - o.p_WO)), min(dyaw, 90.0 - dyaw),
                               abs((r.p_WO[0] - e_r[0] / 2) - (o.p_WO[0] - e_o[0] / 2))))
    return out
