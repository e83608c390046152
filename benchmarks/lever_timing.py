"""In-process planning time of the lever examples: median of N runs, with nodes and solves.

    python benchmarks/lever_timing.py [--runs 5] [--seed 0]

Writes one JSON record per example to stdout. ``median_s`` is the whole in-process
solve (search, independent re-check, plan JSON); ``search_median_s`` the search alone. The
baseline, measured in the same run, is the same search with class/symmetry pruning, the
infeasible-set cache and warm starts off (the naive baseline with finite differences is the
bench issue's), so the ratio is side by side on this machine. Never asserts on time.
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
from planner.search import plan_search                # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ["krang_lever_50kg.yaml", "krang_lever_100kg.yaml", "krang_lever_400kg_no_design.yaml",
            "pedestal_arm_lever.yaml"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--baseline-runs", type=int, default=1)
    args = ap.parse_args()
    for name in EXAMPLES:
        problem = load(ROOT / "examples" / name, args.seed)
        times, search_times, base_times = [], [], []
        for _ in range(args.runs):
            t = time.perf_counter()
            out = solve(problem)                       # search + re-check + plan JSON
            times.append(time.perf_counter() - t)
            t = time.perf_counter()
            plan_search(problem)                       # the search alone, no re-check
            search_times.append(time.perf_counter() - t)
        for _ in range(args.baseline_runs):
            t = time.perf_counter()
            base = plan_search(problem, prune=False, cache=False, warm_start=False)
            base_times.append(time.perf_counter() - t)
        s = out.plan["stats"]
        rec = {"problem": name, "status": out.status.value, "runs": args.runs,
               "median_s": statistics.median(times),
               "search_median_s": statistics.median(search_times), "nodes_expanded": s["nodes_expanded"],
               "solves": s["solves"], "restarts": s["restarts"],
               "baseline_status": base.status.value,
               "baseline_median_s": statistics.median(base_times),
               "baseline_solves": base.stats.solves,
               "speedup_search": statistics.median(base_times) / statistics.median(search_times)}
        print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    main()
