"""Predicted against simulated threshold force over a sweep of lever problems.

Each problem is generated from one seed: a box load (20–200 kg, 0.35–0.7 m deep, 0.6–1.0 m
tall) with a slot under its near side (6–15 cm high, 10–25 cm deep), one fulcrum box of
random size (every face is a candidate base), two planks (1.5–3.0 m). The robot is
``benchmarks/robots/strong_arm.yaml``, whose limits never bind, so what is measured is the
lever mechanics. Each solved design is run in MuJoCo (``planner.physics.simulate``) and its
simulated threshold found by bisection; the prediction is the plan's peak hand force over
the stroke. The target (issue #4): within 15 % of the simulated threshold, never below it.

    python benchmarks/lever_sweep.py [-n 40] [-j 2] [-o sweep.jsonl] [--plot docs/lever_sweep.png]

Records are appended (and fsynced) one per problem, so an interrupted sweep resumes.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
ROBOT = ROOT / "benchmarks" / "robots" / "strong_arm.yaml"


def problem(seed: int) -> dict:
    rng = np.random.default_rng([2026, seed])
    u = lambda a, b: float(np.round(rng.uniform(a, b), 3))          # noqa: E731
    depth, height = u(0.35, 0.7), u(0.6, 1.0)
    lift_h, lift_d = u(0.06, 0.15), u(0.1, min(0.25, 0.45 * depth))
    fulcrum = sorted([u(0.15, 0.45), u(0.15, 0.35), u(0.12, 0.3)], reverse=True)
    return {
        "smplan": 1, "name": f"sweep-{seed}", "domain": "lever", "robot": str(ROBOT),
        "seed": 0, "expect": "solved", "solver": {"restarts": 12},
        "objects": [
            {"name": "load", "shape": "box", "size": [depth, 0.5, height],
             "mass": u(20, 200), "fixed": True, "pose": {"xyz": [2.0, 0.0, height / 2]},
             "lift": [-depth / 2, 0.0, lift_h - height / 2], "lift_depth": lift_d},
            {"name": "block", "shape": "box", "size": fulcrum, "mass": u(8, 25)},
            {"name": "plank_a", "from": "lumber_2x4", "size": [u(1.5, 3.0), 0.089, 0.038],
             "mass": 8},
            {"name": "plank_b", "from": "lumber_2x4", "size": [u(1.5, 3.0), 0.089, 0.038],
             "mass": 8}],
        "goal": {"overturn": "load", "max_hand_force": 1500}}


def run_one(seed: int, timeout_s: float) -> dict:
    from planner.api import load, solve
    from planner.physics.simulate import simulate
    data = problem(seed)
    rec = {"seed": seed, "load_kg": data["objects"][0]["mass"],
           "load_size": data["objects"][0]["size"],
           "lift_height_m": data["objects"][0]["lift"][2] + data["objects"][0]["size"][2] / 2,
           "lift_depth_m": data["objects"][0]["lift_depth"],
           "fulcrum_size": data["objects"][1]["size"],
           "planks_m": [data["objects"][2]["size"][0], data["objects"][3]["size"][0]]}
    t = time.monotonic()
    try:
        out = solve(load(ROOT / "benchmarks" / f"sweep-{seed}.yaml", data=data), timeout_s)
    except Exception as exc:                       # one bad problem never stops the sweep
        return {**rec, "status": "crashed", "error": f"{type(exc).__name__}: {exc}"}
    rec.update(status=out.status.value, solve_s=time.monotonic() - t)
    if out.status.value != "solved":
        closest = (out.plan.get("explanation") or {}).get("closest") or {}
        return {**rec, "binding": closest.get("constraint")}
    plan = out.plan
    st = plan["mechanics"]["stroke"]
    rec.update(fulcrum_face=plan["design"]["objects"]["block"]["base_face"],
               lever=plan["design"]["roles"]["lever"],
               initial_N=st["initial_hand_force_N"], predicted_N=st["peak_hand_force_N"],
               ceiling_contact=st["ceiling_contact_from_tilt_rad"] is not None)
    t = time.monotonic()
    sim, _ = simulate(plan)
    rec.update(simulated_N=sim["simulated_threshold_N"], sim_s=time.monotonic() - t,
               tipped_with_planned=sim["tipped_with_planned_force"],
               tipped_with_85_percent=sim["tipped_with_85_percent"])
    if sim["simulated_threshold_N"]:
        rec["relative_error"] = (rec["predicted_N"] - rec["simulated_N"]) / rec["simulated_N"]
    return rec


def summary(recs: list[dict]) -> dict:
    from planner.physics.simulate import BISECTION_STEPS
    err = np.array([r["relative_error"] for r in recs if r.get("relative_error") is not None])
    out = {"problems": len(recs), "solved": sum(r["status"] == "solved" for r in recs),
           "simulated": int(len(err)),
           "tipped_with_planned": sum(bool(r.get("tipped_with_planned")) for r in recs)}
    if len(err):
        # Under by more than the bisection's bracket (1/2^BISECTION_STEPS of the force it
        # starts from, the planned one) is under for sure; less may be the bracket's rounding.
        step = 2.0 ** -BISECTION_STEPS
        out.update(median_error=float(np.median(err)), worst_over=float(err.max()),
                   worst_under=float(err.min()), within_15=int(np.sum(np.abs(err) <= 0.15)),
                   from_0_to_15=int(np.sum((err >= 0) & (err <= 0.15))),
                   below_simulated=int(np.sum(err < 0)),
                   below_beyond_bisection=int(np.sum(err < -step)))
    return out


def plot(recs: list[dict], out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r = [x for x in recs if x.get("relative_error") is not None]
    sim = np.array([x["simulated_N"] for x in r])
    pred = np.array([x["predicted_N"] for x in r])
    ceil = np.array([x["ceiling_contact"] for x in r])
    fig, ax = plt.subplots(figsize=(6, 5.5))
    top = max(sim.max(), pred.max()) * 1.1 if len(r) else 1.0
    xs = np.array([0, top])
    ax.plot(xs, xs, "k-", lw=1, label="prediction = simulation")
    ax.fill_between(xs, xs, 1.15 * xs, color="tab:green", alpha=0.15, label="target: 0 to +15 %")
    ax.scatter(sim[~ceil], pred[~ceil], s=25, label="lifted at the slot's edge throughout")
    ax.scatter(sim[ceil], pred[ceil], s=25, marker="s",
               label="the slot's ceiling takes over mid-stroke")
    s = summary(recs)
    ax.set(xlabel="simulated threshold (N, MuJoCo)", ylabel="predicted peak hand force (N)",
           xlim=(0, top), ylim=(0, top),
           title=(f"{s['simulated']} designs: prediction median "
                  f"{100 * s.get('median_error', 0):+.0f} %,\nrange "
                  f"{100 * s.get('worst_under', 0):+.0f} … "
                  f"{100 * s.get('worst_over', 0):+.0f} % of the simulated threshold"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=40, help="problems (seeds 0..n-1)")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("-o", "--output", default="lever_sweep.jsonl")
    ap.add_argument("--timeout", type=float, default=60.0, help="per solve (s)")
    ap.add_argument("--plot", default=None, help="write the scatter plot here")
    args = ap.parse_args()
    out = Path(args.output)
    done = {json.loads(line)["seed"] for line in out.read_text().splitlines()} \
        if out.exists() else set()
    todo = [s for s in range(args.n) if s not in done]
    with ProcessPoolExecutor(args.jobs) as pool, out.open("a") as f:
        futures = {pool.submit(run_one, s, args.timeout): s for s in todo}
        for i, fut in enumerate(as_completed(futures), 1):
            try:
                rec = fut.result()
            except Exception as exc:               # a worker that died: record and go on
                rec = {"seed": futures[fut], "status": "crashed", "error": repr(exc)}
            f.write(json.dumps(rec) + "\n")
            f.flush()
            os.fsync(f.fileno())
            err = rec.get("relative_error")
            print(f"[{i}/{len(todo)}] seed {rec['seed']}: {rec['status']}"
                  + (f", predicted {rec['predicted_N']:.0f} N, simulated "
                     f"{rec['simulated_N']:.0f} N ({100 * err:+.1f} %)" if err is not None
                     else ""), file=sys.stderr, flush=True)
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    print(json.dumps(summary(recs)))
    if args.plot:
        plot(recs, Path(args.plot))


if __name__ == "__main__":
    main()
