"""Incompleteness of the lever search over the sweep's random problems, against a baseline
commit measured in the same run.

    python benchmarks/lever_completeness.py [-n 100] [--baseline REV] [--timeout 120]
                                            [-o completeness.jsonl]

For each problem of ``lever_sweep.problem(seed)`` (a box load of 20-200 kg with a slot, a
fulcrum box, two planks; seeds 0..n-1): solve with the default settings; where that finds no
design, solve again with 8x the restarts. A problem that 8x the restarts solves was one the
default search wrongly gave up on (or, before certificates, wrongly called proven
infeasible): the incompleteness rate is their share of the problems the default search did
not solve. Also the statuses (how many "infeasible" answers, i.e. claimed proofs) and the
median and worst solve times. One JSON line per (tree, problem) is appended to the output,
so an interrupted run resumes; never asserts on time.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from lever_sweep import problem   # noqa: E402

WORKER = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from planner.api import load, solve
data = json.loads(sys.argv[2])
restarts = int(sys.argv[3])
data["solver"] = {"restarts": restarts}
t = time.perf_counter()
o = solve(load(sys.argv[1] + "/examples/generated.yaml", data=data), float(sys.argv[4]))
print(json.dumps({"status": o.status.value, "time_s": time.perf_counter() - t}))
"""


def run(tree: Path, data: dict, restarts: int, timeout: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    try:
        res = subprocess.run([sys.executable, "-c", WORKER, str(tree), json.dumps(data),
                              str(restarts), str(timeout)], capture_output=True, text=True,
                             env=env, cwd=tree, timeout=timeout * 2 + 60)
        return json.loads(res.stdout.strip().splitlines()[-1])
    except (subprocess.TimeoutExpired, IndexError, json.JSONDecodeError):
        return {"status": "error", "time_s": None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=100)
    ap.add_argument("--baseline")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("-o", "--output", default="lever_completeness.jsonl")
    ap.add_argument("--trees", nargs="*", default=None, help="only these (this, baseline)")
    args = ap.parse_args()
    out = Path(args.output)
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["tree"], r["seed"]))
    trees = {"this": ROOT}
    tmp = None
    if args.baseline:
        tmp = tempfile.mkdtemp(prefix="smplan-baseline-")
        subprocess.run(["git", "worktree", "add", "--detach", tmp, args.baseline], cwd=ROOT,
                       check=True, capture_output=True)
        trees["baseline"] = Path(tmp)
    if args.trees:
        trees = {k: v for k, v in trees.items() if k in args.trees}
    try:
        with open(out, "a") as f:
            for seed in range(args.n):
                data = problem(seed)
                for name, tree in trees.items():
                    if (name, seed) in done:
                        continue
                    first = run(tree, data, 12, args.timeout)
                    rec = {"tree": name, "seed": seed, "status": first["status"],
                           "time_s": first["time_s"]}
                    if first["status"] != "solved":
                        again = run(tree, data, 96, args.timeout * 8)
                        rec.update(status_8x=again["status"], time_8x_s=again["time_s"])
                    f.write(json.dumps(rec) + "\n")
                    f.flush()
                    os.fsync(f.fileno())
                    print(json.dumps(rec), flush=True)
    finally:
        if tmp:
            subprocess.run(["git", "worktree", "remove", "--force", tmp], cwd=ROOT,
                           capture_output=True)
    summarise([json.loads(line) for line in out.read_text().splitlines()])


def summarise(recs: list[dict]) -> None:
    for name in sorted({r["tree"] for r in recs}):
        mine = [r for r in recs if r["tree"] == name]
        unsolved = [r for r in mine if r["status"] != "solved"]
        found = [r for r in unsolved if r.get("status_8x") == "solved"]
        times = [r["time_s"] for r in mine if r["time_s"] is not None]
        counts = {}
        for r in mine:
            counts[r["status"]] = counts.get(r["status"], 0) + 1
        print(json.dumps({
            "tree": name, "problems": len(mine), "statuses": counts,
            "not_solved": len(unsolved), "solved_with_8x_restarts": len(found),
            "incompleteness": len(found) / len(unsolved) if unsolved else 0.0,
            "false_proofs": sum(r["status"] == "infeasible" for r in found),
            "median_s": statistics.median(times) if times else None,
            "worst_s": max(times) if times else None}))


if __name__ == "__main__":
    main()
