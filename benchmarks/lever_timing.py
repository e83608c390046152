"""In-process planning time of the lever examples over seeds, against a baseline commit
measured in the same run, and the whole commands' times.

    python benchmarks/lever_timing.py [--seeds 0-9] [--baseline REV [--paired]] [--commands]

For each example and seed: the status, the time of ``planner.api.solve`` (search,
independent re-check, plan JSON; loading excluded) and the planned force (the stroke's peak
hand force), in this checkout and, with ``--baseline``, in a git worktree of REV made for
the run (the same worker code imported from there, solving this checkout's problem files).
Prints one JSON record per (tree, example) with the per-seed figures and the median time,
then a table with the ratios and the planned forces' range over the seeds; ``--paired`` runs
the two trees at the same time (one core each: one scoring thread), so that both see the
machine as it is then.
``--commands``
also times whole commands (median of 5: ``smplan solve`` on the 50 kg example, ``smplan
--help``, ``smplan validate``). Never asserts on time.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ["krang_lever_50kg.yaml", "krang_lever_100kg.yaml", "pedestal_arm_lever.yaml",
            "krang_lever_500kg_no_design.yaml", "krang_lever_50kg_yawed.yaml"]

# Run inside the tree measured (this checkout or the baseline's worktree), one process per
# example, so that one tree's caches never help the other.
WORKER = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from planner.api import load, solve
name, seeds = sys.argv[2], [int(s) for s in sys.argv[3].split(",")]
out = []
for seed in seeds:
    p = load(sys.argv[4] + "/" + name, seed)
    t = time.perf_counter()
    o = solve(p)
    peak = ((o.plan.get("mechanics") or {}).get("stroke") or {}).get("peak_hand_force_N")
    out.append({"seed": seed, "status": o.status.value, "time_s": time.perf_counter() - t,
                "peak_N": peak})
print(json.dumps(out))
"""


def start(tree: Path, name: str, seeds: list[int], threads: int | None = None
          ) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(tree))
    if threads:         # the planner's scoring threads (planner/core/threads.py)
        env["SMPLAN_EVAL_THREADS"] = str(threads)
    # Both trees solve this checkout's problem files: the same problems, whatever the
    # baseline's examples were then.
    return subprocess.Popen([sys.executable, "-c", WORKER, str(tree), name,
                             ",".join(map(str, seeds)), str(ROOT / "examples")],
                            stdout=subprocess.PIPE, text=True, env=env, cwd=tree)


def finish(proc: subprocess.Popen) -> list[dict]:
    out, _ = proc.communicate()
    if proc.returncode:
        raise subprocess.CalledProcessError(proc.returncode, proc.args)
    return json.loads(out.strip().splitlines()[-1])


def seeds_arg(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def whole(cmd: list[str], runs: int = 5) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(cmd, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=seeds_arg, default=list(range(10)))
    ap.add_argument("--baseline", help="a git revision to measure in the same run")
    ap.add_argument("--examples", nargs="*", default=EXAMPLES)
    ap.add_argument("--commands", action="store_true")
    ap.add_argument("--paired", action="store_true",
                    help="run the two trees at the same time, one process each: a machine "
                         "whose speed drifts between the trees' runs skews their ratio (the "
                         "500 kg proof of one tree: 26.2 s, then 19.2 s an hour later)")
    args = ap.parse_args()
    trees = {"this": ROOT}
    tmp = None
    if args.baseline:
        tmp = tempfile.mkdtemp(prefix="smplan-baseline-")
        subprocess.run(["git", "worktree", "add", "--detach", tmp, args.baseline], cwd=ROOT,
                       check=True, capture_output=True)
        trees["baseline"] = Path(tmp)
    rows = {}
    try:
        for name in args.examples:
            if args.paired:     # both trees at once, one core each: the same machine state
                procs = {t: start(tree, name, args.seeds, threads=1)
                         for t, tree in trees.items()}
                got = {t: finish(p) for t, p in procs.items()}
            for tree_name, tree in trees.items():
                recs = got[tree_name] if args.paired else finish(start(tree, name, args.seeds))
                med = statistics.median(r["time_s"] for r in recs)
                rec = {"tree": tree_name, "example": name, "median_s": med,
                       "statuses": [r["status"] for r in recs],
                       "times_s": [round(r["time_s"], 3) for r in recs],
                       "peaks_N": [r.get("peak_N") for r in recs]}
                print(json.dumps(rec), flush=True)
                rows[(tree_name, name)] = rec
    finally:
        if tmp:
            subprocess.run(["git", "worktree", "remove", "--force", tmp], cwd=ROOT,
                           capture_output=True)
    print(f"\n{'example':36s} {'median s':>9s} {'statuses':>28s} {'peak N':>13s}" +
          (f" {'baseline s':>11s} {'baseline statuses':>28s} {'peak N':>13s} {'speedup':>8s}"
           if args.baseline else ""))
    for name in args.examples:
        a = rows[("this", name)]
        line = f"{name:36s} {a['median_s']:9.2f} {_counts(a['statuses']):>28s} {_span(a):>13s}"
        if args.baseline:
            b = rows[("baseline", name)]
            line += (f" {b['median_s']:11.2f} {_counts(b['statuses']):>28s} {_span(b):>13s} "
                     f"{b['median_s'] / a['median_s']:7.1f}x")
        print(line)
    if args.commands:
        smplan = [sys.executable, "-m", "planner.cli"] if not _has_script() else ["smplan"]
        ex = str(ROOT / "examples" / "krang_lever_50kg.yaml")
        for label, cmd in (("smplan solve krang_lever_50kg.yaml", smplan + ["solve", ex, "-q",
                                                                           "-o", os.devnull]),
                           ("smplan --help", smplan + ["--help"]),
                           ("smplan validate krang_lever_50kg.yaml", smplan + ["validate",
                                                                                ex])):
            print(json.dumps({"command": label, "median_s": whole(cmd)}), flush=True)


def _span(rec: dict) -> str:
    """The planned (peak hand) forces' range over the seeds that solved."""
    peaks = [f for f in rec.get("peaks_N", []) if f is not None]
    return f"{min(peaks):.1f}-{max(peaks):.1f}" if peaks else "-"


def _counts(statuses: list[str]) -> str:
    out = {}
    for s in statuses:
        out[s] = out.get(s, 0) + 1
    return ", ".join(f"{k} {v}" for k, v in sorted(out.items()))


def _has_script() -> bool:
    from shutil import which
    return which("smplan") is not None


if __name__ == "__main__":
    main()
