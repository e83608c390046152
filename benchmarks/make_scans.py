"""Render the shipped example scans (examples/scans/*.pcd) from the example problems.

    python benchmarks/make_scans.py            # writes examples/scans/{lever,stairs}_*.pcd

Each is one camera's view at 320 x 240 (the Kinect's field of view at half its resolution),
Kinect-like noise, thinned to one point per 1 cm voxel so a file stays well under 1 MB. The
points are in the camera's optical frame; the camera pose is the PCD's VIEWPOINT.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from planner.api import load
from planner.scan.cloud import write_pcd
from planner.scan.pose import look_at
from planner.scan.render import VIEWS, Camera, render, voxel_thin

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = {"lever": "krang_lever_50kg", "stairs": "stairs_two_step_window"}


def main() -> None:
    out = ROOT / "examples" / "scans"
    out.mkdir(exist_ok=True)
    for short, example in SHIPPED.items():
        problem = load(ROOT / "examples" / f"{example}.yaml")
        rng = np.random.default_rng(0)
        for k, (eye, target) in enumerate(VIEWS[example]):
            X_WC = look_at(eye, target)
            r = render(problem, X_WC, rng, Camera().scaled(0.5))
            pts = voxel_thin(r.points_C, 0.01)
            path = write_pcd(out / f"{short}_{'ab'[k]}.pcd", pts, X_WC)
            kb = path.stat().st_size / 1e3
            print(f"{path.relative_to(ROOT)}: {len(pts)} points, {kb:.0f} kB")


if __name__ == "__main__":
    main()
