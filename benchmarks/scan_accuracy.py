"""Recognition accuracy on scans rendered from the examples: per object, the error of the
world-frame extents, the centre and the yaw of what `smplan scene` recovers.

    python benchmarks/scan_accuracy.py [--scale 0.5]    # one JSON record per example

The renders are the tests' (planner/scan/fixtures.py: the camera poses of
planner/scan/render.py's VIEWS, Kinect-like noise). Extents flagged as lower bounds and, for
objects with one, the centre are left out of the maxima (they are reported apart).
"""
from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from planner.api import load
from planner.scan.fixtures import render_example, write_user_catalog, yaw_of
from planner.scan.match import catalog
from planner.scan.render import VIEWS
from planner.scan.scene import SceneSettings, recognise

ROOT = Path(__file__).resolve().parent.parent
DENSITY = {"ramp_platform": 470.0}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scale", type=float, default=0.5, help="resolution factor of 640 x 480")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        entries = catalog([write_user_catalog(Path(tmp) / "objects")])
        for example in VIEWS:
            original = load(ROOT / "examples" / f"{example}.yaml")
            scans = render_example(original, example, Path(tmp) / example, scale=args.scale)
            scene = recognise(scans, [None] * len(scans), entries, 0,
                              SceneSettings(density=DENSITY.get(example, 100.0)))
            rows = []
            for o in original.objects:
                if o.p_WO is None:
                    continue
                f = min(scene.found, key=lambda c: float(np.linalg.norm(c.p_GO - o.p_WO)))
                lower = np.zeros(3, bool) if f.match else (
                    (np.abs(f.R_GO) > 0.5) @ np.array(f.fit.lower_bound, bool))
                e_o = np.abs(o.R_WO) @ o.body.extents_m
                e_f = np.abs(f.R_GO) @ np.array(f.size if f.shape == "box" else f.size)
                fit_e = np.abs(f.fit.R_GO) @ np.array(f.fit.size)
                dyaw = abs(yaw_of(f.R_GO) - yaw_of(o.R_WO))
                rows.append({"object": o.name, "found": f.name,
                             "match": f.match.entry.name if f.match else None,
                             "size_err_m": float(np.max(np.abs(e_f - e_o)[~lower], initial=0)),
                             "fit_size_err_m": float(np.max(np.abs(fit_e - e_o)[~lower],
                                                            initial=0)),
                             "lower_bound_axes": "".join("xyz"[i] for i in range(3) if lower[i]),
                             "pos_err_m": None if lower.any() else
                             float(np.linalg.norm(f.p_GO - o.p_WO)),
                             "yaw_err_deg": min(dyaw, 90 - dyaw), "hollow": f.fit.hollow,
                             "outliers": f.fit.outliers})
            print(json.dumps({"example": example, "scale": args.scale,
                              "points": len(scene.cloud), "time_s": scene.timings["total_s"],
                              "objects": rows}))


if __name__ == "__main__":
    main()
