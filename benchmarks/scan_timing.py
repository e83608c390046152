"""Speed of `smplan scene`: one 640 x 480 depth image (~240 000 points) to a problem file.

    python benchmarks/scan_timing.py [--runs 7]     # one JSON record per run, then a summary

The image is the two-step stairs example seen from its camera pose (planner/scan/render.py),
written as a binary PCD. Two figures: in-process (planner.scan.command.run: read, ground,
clusters, fits, catalog, the problem text and its validation) and the whole command in a new
process (`smplan scene scan.pcd ... -o problem.yaml`, Python's start and imports included).
No assertion on time: the README quotes the figure this prints.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planner.api import load
from planner.scan import command
from planner.scan.fixtures import render_example

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = "stairs_two_step_window"
ARGS = ["--domain", "stairs", "--density", "100", "--goal",
        "reach={height: 0.8, at: {x: 2.0}}", "--goal", "max_rise=0.32", "--goal",
        "min_tread=0.35", "--goal", "min_width=0.4", "--set", "box_1.mass=2000"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        (scan,) = render_example(load(ROOT / "examples" / f"{EXAMPLE}.yaml"), EXAMPLE,
                                 Path(tmp))
        out = Path(tmp) / "problem.yaml"
        inproc, whole = [], []
        for i in range(args.runs):
            t = time.perf_counter()
            res = command.run([scan], (), "stairs", ARGS[5:6] + ARGS[7:12:2], (), 100.0, (),
                              ["box_1.mass=2000"], None, 0, out, None)
            dt = time.perf_counter() - t
            inproc.append(dt)
            print(json.dumps({"kind": "in_process", "run": i, "time_s": round(dt, 4),
                              "points": len(res.scene.cloud), "objects": len(res.scene.found),
                              "missing": list(res.missing), **{k: round(v, 4) for k, v in
                                                             res.scene.timings.items()}}))
        for i in range(max(1, args.runs // 2)):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "planner.cli", "scene", str(scan), *ARGS, "-o",
                            str(out), "-q"], check=True, cwd=ROOT)
            dt = time.perf_counter() - t
            whole.append(dt)
            print(json.dumps({"kind": "whole_command", "run": i, "time_s": round(dt, 4)}))
        print(json.dumps({"summary": True, "points": len(res.scene.cloud),
                          "in_process_median_s": round(statistics.median(inproc), 3),
                          "whole_command_median_s": round(statistics.median(whole), 3)}))


if __name__ == "__main__":
    main()
