"""Random stairs problems (``planner.bench.generate.random_stairs``, 2-6 boxes): each solved with the LP path and with
LM only, every LP design re-checked and run in MuJoCo (2 s, a 20 kg vehicle per tread).

    python benchmarks/stairs_sweep.py [-n 40] [--start 0] [-o results.jsonl]

Prints one JSON record per problem and a summary: how many have a design, whether the two
solvers agree (LP is exact on each node, so a design LM finds the LP must find too), how many
LP designs stand, and the times. Never asserts.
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
            sim, _ = simulate_structure(out.plan)
            rec["stood"] = sim["stood"]
            rec["max_displacement_m"] = sim["max_displacement_m"]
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
        "stood": sum(r.get("stood", False) for r in solved),
        "lp_median_s": statistics.median(r["lp_s"] for r in recs),
        "lm_median_s": statistics.median(r["lm_s"] for r in recs),
        "lp_max_s": max(r["lp_s"] for r in recs), "lm_max_s": max(r["lm_s"] for r in recs)}
    print(json.dumps({"summary": summary}), flush=True)


if __name__ == "__main__":
    main()
