"""In-process planning time of the stairs, bridge and ramp examples, the LP path on and off,
measured side by side in one run (median of N runs each, interleaved so machine noise hits
both alike).

    python benchmarks/structure_timing.py [--runs 5] [--seed 0]

One JSON record per example on stdout: ``lp_median_s`` with the LP path (a node whose
residuals are all affine is one HiGHS linear program), ``lm_median_s`` the same search with
every node solved by LM restarts (variant ``no_lp``), their ratio, and each one's nodes,
solves, LP solves, constant failures and restarts. Never asserts on time.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from planner.api import load, solve                   # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ["stairs_six_box.yaml", "stairs_two_step_window.yaml",
            "stairs_too_high_no_design.yaml", "bridge_gap.yaml", "bridge_too_wide_no_design.yaml",
            "ramp_platform.yaml", "ramp_raised_window.yaml"]
# Variants: (name, example, goal keys replaced). A lane wider than any crate: no design, and
# the search must exhaust the columns the heights allow (the LP proves each step node).
VARIANTS = [("stairs_six_box, min_width 0.7 (no design)", "stairs_six_box.yaml",
             {"min_width": 0.7})]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cases = [(n, n, {}) for n in EXAMPLES] + VARIANTS
    for name, file, goal in cases:
        data = None
        if goal:
            data = yaml.safe_load((ROOT / "examples" / file).read_text())
            data["goal"].update(goal)
            data["expect"] = "infeasible"
        problem = load(ROOT / "examples" / file, args.seed, data=data)
        solve(problem)                                  # warm caches (CasADi, imports)
        times: dict[str, list[float]] = {"smplan": [], "no_lp": []}
        outs = {}
        for _ in range(args.runs):
            for variant in times:
                t = time.perf_counter()
                outs[variant] = solve(problem, variant=variant)
                times[variant].append(time.perf_counter() - t)
        rec = {"problem": name, "runs": args.runs}
        for variant, key in (("smplan", "lp"), ("no_lp", "lm")):
            s = outs[variant].plan["stats"]
            rec.update({f"{key}_status": outs[variant].status.value,
                        f"{key}_median_s": statistics.median(times[variant]),
                        f"{key}_nodes_expanded": s["nodes_expanded"], f"{key}_solves": s["solves"],
                        f"{key}_lp_solves": s["lp_solves"],
                        f"{key}_constant_fails": s["constant_fails"],
                        f"{key}_restarts": s["restarts"]})
        rec["lm_over_lp"] = rec["lm_median_s"] / rec["lp_median_s"]
        print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    main()
