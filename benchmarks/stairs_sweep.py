"""Random stairs problems (``planner.bench.generate.random_stairs``, 2-6 boxes): each solved
with the LP path and with LM only, every LP design re-checked and run in MuJoCo as ``smplan
simulate`` runs it (2 s each: a 20 kg vehicle on every tread's centre, then one alone at each
corner of each tread).

    python benchmarks/stairs_sweep.py [-n 40] [--start 0] [-o results.jsonl]

Prints one JSON record per problem and a summary: how many have a design, whether the two
solvers agree (LP is exact on each node, so a design LM finds the LP must find too), how many
LP designs stand with the vehicles at the centres and how many at every corner too, the
largest displacement in a corner run, and the times. Never asserts.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from planner.api import load, solve                   # noqa: E402
from planner.bench.generate import random_stairs             # noqa: E402
from planner.physics.simulate import simulate_structure       # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def run(seed: int) -> dict:
    n = 2 + seed % 5
    problem = load(ROOT / "examples" / "generated.yaml", data=random_stairs(n, seed))
    rec = {"seed": seed, "boxes": n}
    for variant, key in (("smplan", "lp"), ("no_lp", "lm")):
        t = time.perf_counter()
        out = solve(problem, timeout_s=120, variant=variant)
        rec[f"{key}_s"] = time.perf_counter() - t
        rec[f"{key}_status"] = out.status.value
        rec[f"{key}_solves"] = out.plan["stats"]["solves"]
        if variant == "smplan" and out.status.value == "solved":
            rec["verified"] = bool(out.plan["verification"]["ok"])
            t = time.perf_counter()
            sim, _ = simulate_structure(out.plan)
            rec["sim_s"] = time.perf_counter() - t
            centre, corners = sim["runs"][0], sim["runs"][1:]
            rec["stood"] = sim["stood"]                 # in every run
            rec["stood_centre"] = centre["stood"]
            rec["corner_runs"] = len(corners)
            rec["corner_runs_stood"] = sum(r["stood"] for r in corners)
            rec["max_displacement_m"] = sim["max_displacement_m"]
            rec["centre_displacement_m"] = centre["max_displacement_m"]
            worst = max(corners, key=lambda r: r["max_displacement_m"])
            rec["corner_displacement_m"] = worst["max_displacement_m"]
            rec["worst_corner"] = f"tread {worst['spot']} {worst['placement']}"
            rec["steps"] = len(out.plan["structure"]["steps"])
            rec["boxes_used"] = len(out.plan["design"]["objects"])
    return rec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("-n", type=int, default=40)
    ap.add_argument("--start", type=int, default=0)
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args()
    recs = []
    for seed in range(args.start, args.start + args.n):
        rec = run(seed)
        recs.append(rec)
        print(json.dumps(rec), flush=True)
        if args.output:
            with args.output.open("a") as f:
                f.write(json.dumps(rec) + "\n")
    solved = [r for r in recs if r["lp_status"] == "solved"]
    summary = {
        "problems": len(recs), "lp_solved": len(solved),
        "lm_solved": sum(r["lm_status"] == "solved" for r in recs),
        "lm_solved_but_lp_not": sum(r["lm_status"] == "solved" != r["lp_status"] for r in recs),
        "lp_solved_but_lm_not": sum(r["lp_status"] == "solved" != r["lm_status"] for r in recs),
        "verified": sum(r.get("verified", False) for r in solved),
        "stood_centre": sum(r.get("stood_centre", False) for r in solved),
        "stood_every_corner": sum(r.get("corner_runs_stood") == r.get("corner_runs")
                                  for r in solved),
        "stood": sum(r.get("stood", False) for r in solved),
        "corner_runs": sum(r.get("corner_runs", 0) for r in solved),
        "max_corner_displacement_m": max((r["corner_displacement_m"] for r in solved),
                                         default=None),
        "max_centre_displacement_m": max((r["centre_displacement_m"] for r in solved),
                                         default=None),
        "sim_median_s": statistics.median(r["sim_s"] for r in solved) if solved else None,
        "lp_median_s": statistics.median(r["lp_s"] for r in recs),
        "lm_median_s": statistics.median(r["lm_s"] for r in recs),
        "lp_max_s": max(r["lp_s"] for r in recs), "lm_max_s": max(r["lm_s"] for r in recs)}
    print(json.dumps({"summary": summary}), flush=True)


if __name__ == "__main__":
    main()
