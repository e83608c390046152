"""Do lever designs still tip the load in MuJoCo when placed a little off, on friction not
known to two digits? (issue 17, item 2).

For each problem — the lever examples that solve and sweep problems of
``benchmarks/lever_sweep.py`` (the strong_arm robot, whose limits never bind) — two plans are
solved: tolerance off (the problem as it is) and tolerance on (the problem with a
``tolerance`` box added). Each plan is then run in MuJoCo, the planned force held (no
bisection), at its planned pose (the nominal trial) and at K random perturbations drawn
uniformly within the box: the fulcrum moved along and across the lever's heading and turned,
the lever slid along its length and turned (``checks.tolerance.Perturbation``, the lever laid
down again by ``perturbed_plan``), and the three contacts of the lever each given a Coulomb
coefficient from the box's range (tip on load, lever on fulcrum, fulcrum on ground; the load's
own pivot on the ground keeps the plan's). Both plans of a problem see the same K
perturbations, drawn from a generator seeded by the problem's name.

The force held: tolerance off, the plan's stroke peak (``simulate.planned_force``: what the
executor tells the robot); tolerance on, the worst peak over the box's corners
(``verification.tolerance.worst_peak_hand_force_N``), the force the plan says the robot must
be ready for when it cannot know where in the box it is.

A Krang problem may have no design at 2 cm (its stroke ends at the edge of Krang's reach):
smaller boxes are then tried in turn (``--boxes``); the record names the box solved and the
statuses of the ones that were not. A problem's off plan is tried in the same box as its on
plan (the first box if none solved).

    python benchmarks/perturbation_trials.py [-n 10] [-k 24] [-j 2] [-o trials.jsonl]
        [--boxes 0.02:0.05,0.01:0.025] [--only example:] [--timeout 120]

Records are appended (and fsynced) one per problem, so an interrupted run resumes; the
summary table is printed at the end (``--summary-only``: just the table, from the file).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import zlib
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

EXAMPLES = ["krang_lever_50kg", "krang_lever_50kg_yawed", "krang_lever_100kg",
            "pedestal_arm_lever", "prism_lever_mesh_log", "krang_lever_short_plank_steep"]
# Sweep seeds (lever_sweep.problem): the first twenty that had a design in the committed sweep
# (results_lever_sweep.jsonl as committed at 4e0a30b); 11 and 22 now end "incomplete" (no
# design).
SWEEP_SEEDS = [0, 2, 8, 11, 13, 19, 21, 22, 25, 33, 34, 35, 41, 47, 51, 56, 59, 62, 65, 66]
FRICTION = "0.45:0.75"
# The boxes (position m, yaw rad) a problem's tolerance-on plan is solved in, largest first
# (``--boxes``); the first that solves is used.
BOXES = "0.02:0.05,0.01:0.025,0.005:0.0125"


def boxes(text: str, friction: str = FRICTION) -> list[dict]:
    """``--boxes`` "0.02:0.05,0.01:0.025" and ``--friction`` "0.45:0.75" (or "none": the
    plan's own coefficients, the pose alone perturbed) as tolerance mappings."""
    mu = None if friction == "none" else [float(v) for v in friction.split(":")]
    out = []
    for item in text.split(","):
        pos, yaw = (float(v) for v in item.split(":"))
        out.append({"position": pos, "yaw": yaw, "friction": mu})
    return out


def problems(n_sweep: int) -> list[tuple[str, Path, dict]]:
    """(key, path, problem data) for the examples and the first ``n_sweep`` sweep seeds."""
    from lever_sweep import problem
    out = []
    for name in EXAMPLES:
        path = ROOT / "examples" / f"{name}.yaml"
        out.append((f"example:{name}", path, yaml.safe_load(path.read_text())))
    for seed in SWEEP_SEEDS[:n_sweep]:
        out.append((f"sweep:{seed}", ROOT / "benchmarks" / f"sweep-{seed}.yaml", problem(seed)))
    return out


def draw(rng: np.random.Generator, box: dict):
    """One perturbation uniform within ``box``: the pose's and the three contacts'
    coefficients (tip on load, lever on fulcrum, fulcrum on ground; None: the plan's)."""
    from planner.checks.tolerance import Perturbation
    p, y = box["position"], box["yaw"]
    pert = Perturbation(*(float(v) for v in rng.uniform(-1, 1, 5) * [p, p, y, p, y]))
    mu = rng.uniform(0, 1, 3)                      # drawn either way: the same poses follow
    if box["friction"] is None:
        return pert, None
    lo, hi = box["friction"]
    return pert, tuple(float(lo + (hi - lo) * v) for v in mu)


def lever_use(plan: dict) -> dict:
    return next(u["args"] for u in plan["design"]["constraints"]
                if u["template"] == "lever_moment")


def trial(plan: dict, pert, friction, force_N: float) -> dict:
    """One MuJoCo push of ``plan`` at perturbation ``pert`` with contact coefficients
    ``friction`` (tip, fulcrum, ground; None: the plan's own), ``force_N`` held. Also the
    model's stroke there (``stroke.run``, no robot): its peak force and whether it completes,
    the figure to compare a failure with."""
    from dataclasses import replace

    from planner.checks.scene import Scene
    from planner.checks.tolerance import perturbed_plan
    from planner.checks.verify import lever_setup
    from planner.physics.simulate import LeverSim
    from planner.physics.stroke import run
    a = lever_use(plan)
    rec = {"perturbation": pert.json(), "friction": friction, "force_N": force_N}
    p2 = perturbed_plan(plan, a, pert)
    if p2 is None:
        return {**rec, "tipped": False, "unseated": True}
    setup = lever_setup(Scene(p2), a)[0]
    if friction is not None:
        setup = replace(setup, q=replace(setup.q, mu_tip=friction[0], mu_fulcrum=friction[1]),
                        mu_ground=friction[2])
    st = run(setup)
    rec.update(model_peak_N=st["peak_hand_force_N"], model_complete=st["complete"],
               model_failure=st["failure"],
               model_fulcrum_friction_ratio=st["max_fulcrum_friction_ratio"],
               model_ground_friction_ratio=st["max_fulcrum_ground_friction_ratio"],
               model_cop_inside_m=st["min_fulcrum_cop_inside_m"])
    # The push's length and the tilt that counts as tipped, for LeverSim (perturbed_plan
    # drops the planned stroke's figures): this pose's stroke, the planned one's if longer.
    planned = plan["mechanics"]["stroke"]
    p2["mechanics"]["stroke"] = {"tilt_needed_rad": planned["tilt_needed_rad"],
                                 "stroke_m": max(st["stroke_m"], planned["stroke_m"])}
    lever, fulcrum, load = a["lever_face"][0], a["edge"][0], a["load"]
    contact = None if friction is None else {
        (lever, load): friction[0], (lever, fulcrum): friction[1], (fulcrum, "ground"): friction[2]}
    t = time.monotonic()
    r = LeverSim(p2, contact_friction=contact).run(force_N)
    return {**rec, "tipped": r.tipped, "max_tilt_rad": r.max_tilt_rad,
            "sim_s": time.monotonic() - t}


def trials(plan: dict, force_N: float, box: dict, key: str, k: int) -> dict:
    """The nominal trial and ``k`` perturbed ones; the same draws for every plan of ``key``."""
    from planner.checks.tolerance import Perturbation
    rng = np.random.default_rng([17, zlib.crc32(key.encode())])
    nominal = trial(plan, Perturbation(), None, force_N)
    runs = [trial(plan, *draw(rng, box), force_N) for _ in range(k)]
    return {"force_N": force_N, "nominal_tipped": nominal["tipped"], "nominal": nominal,
            "tipped": sum(r["tipped"] for r in runs), "trials": runs}


def _solve(path: Path, data: dict, timeout_s: float) -> tuple[str, dict | None, float]:
    from planner.api import load, solve
    t = time.monotonic()
    try:
        out = solve(load(path, data=data), timeout_s)
    except Exception as exc:                       # one bad problem never stops the run
        why = str(exc).replace(f"{ROOT}{os.sep}", "")      # the record names no machine path
        return f"crashed: {type(exc).__name__}: {why}", None, time.monotonic() - t
    plan = out.plan if out.status.value == "solved" else None
    return out.status.value, plan, time.monotonic() - t


def _design(plan: dict) -> dict:
    """What tells two designs apart: the roles and the objects' base faces and poses."""
    objs = plan["design"]["objects"]
    return {"roles": plan["design"]["roles"],
            "objects": {n: {"base_face": o.get("base_face"),
                            "position": [round(v, 4) for v in o["position"]]}
                        for n, o in objs.items()}}


def in_box(plan: dict, box: dict) -> dict:
    """The re-check of ``plan`` at the corners of ``box`` (``verify_tolerance.within_tolerance``): what
    a tolerance-on solve would have said of this design, to set beside MuJoCo's trials."""
    import copy

    from planner.checks.verify import analyse
    p = copy.deepcopy(plan)
    p["scene"]["tolerance"] = box
    tol = analyse(p).verification["tolerance"]
    return {"ok": tol["ok"], "worst_peak_N": tol["worst_peak_hand_force_N"],
            "unseated": len(tol["unseated"]),
            "failures": [{k: f[k] for k in ("check", "value", "op", "limit", "at_text")}
                         for f in tol["failures"]]}


def run_problem(key: str, path: Path, data: dict, k: int, timeout_s: float,
                box_list: list[dict]) -> dict:
    from planner.physics.simulate import planned_force
    rec = {"key": key, "robot": data["robot"] if key.startswith("example:") else "strong_arm",
           "k": k}
    status, off, secs = _solve(path, data, timeout_s)
    rec["off"] = {"status": status, "solve_s": secs}
    if off is None:
        return rec
    attempts = []
    on = box = None
    for b in box_list:
        # A problem's friction range not written: its own coefficients (null is refused).
        tol = {name: v for name, v in b.items() if v is not None}
        status, on, secs = _solve(path, {**data, "tolerance": tol}, timeout_s)
        attempts.append({"box": b, "status": status, "solve_s": secs})
        if on is not None:
            box = b
            break
    rec["on_attempts"] = attempts
    box = box or box_list[0]
    rec["box"] = box
    st = off["mechanics"]["stroke"]
    rec["off"].update(design=_design(off), peak_N=st["peak_hand_force_N"],
                      in_box=in_box(off, box),
                      **trials(off, planned_force(off), box, key, k))
    if on is not None:
        tol = on["verification"]["tolerance"]
        rec["on"] = {"status": "solved", "solve_s": attempts[-1]["solve_s"],
                     "design": _design(on), "same_design": _design(on) == _design(off),
                     "peak_N": on["mechanics"]["stroke"]["peak_hand_force_N"],
                     "worst_peak_N": tol["worst_peak_hand_force_N"],
                     "worst_peak_at": tol["worst_peak_at"],
                     **trials(on, tol["worst_peak_hand_force_N"], box, key, k)}
    return rec


def rounded(x, digits: int = 6):
    """A record with its floats to ``digits`` significant digits (the file stays small)."""
    if isinstance(x, float):
        return float(f"{x:.{digits}g}")
    if isinstance(x, dict):
        return {k: rounded(v, digits) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [rounded(v, digits) for v in x]
    return x


def summary(recs: list[dict]) -> list[dict]:
    """One row per problem, and the overall row: trials tipped, tolerance off and on."""
    rows = []
    def order(r):                                  # examples by name, then seeds by number
        kind, name = r["key"].split(":", 1)
        return kind != "example", int(name) if name.isdigit() else 0, name
    for r in sorted(recs, key=order):
        row = {"key": r["key"], "off": r["off"]["status"], "box": r.get("box")}
        for side in ("off", "on"):
            s = r.get(side) or {}
            if "trials" in s:
                row[f"{side}_force_N"] = s["force_N"]
                row[f"{side}_nominal"] = s["nominal_tipped"]
                row[f"{side}_tipped"] = (s["tipped"], len(s["trials"]))
        box_check = (r["off"].get("in_box") or {}).get("ok")
        row["off_in_box"] = {True: "passes", False: "refused", None: "-"}[box_check]
        row["on"] = (r.get("on") or {}).get("status") or \
            " / ".join(a["status"] for a in r.get("on_attempts", [])) or "-"
        rows.append(row)
    return rows


def table(recs: list[dict]) -> str:
    rows = summary(recs)
    lines = [f"{'problem':38} {'box (m, rad)':>14} {'off: F (N)':>10} {'tipped':>9}"
             f" {'re-check':>8} {'on: F (N)':>10} {'tipped':>9}  on-plan status"]
    tot = {"off": [0, 0], "on": [0, 0]}
    for row in rows:
        box = row["box"]
        cells = [f"{row['key']:38}",
                 f"{box['position']:g}, {box['yaw']:g}".rjust(14) if box else " " * 14]
        for side in ("off", "on"):
            if f"{side}_tipped" in row:
                n, m = row[f"{side}_tipped"]
                tot[side][0] += n
                tot[side][1] += m
                mark = " " if row[f"{side}_nominal"] else "*"
                cells += [f"{row[f'{side}_force_N']:10.1f}", f"{n:>4}/{m:<3}{mark}"]
            else:
                cells += [f"{'-':>10}", f"{'-':>9}"]
            if side == "off":
                cells.append(f"{row['off_in_box']:>8}")
        cells.append(f" {row['on'] if row['off'] == 'solved' else 'off: ' + row['off']}")
        lines.append(" ".join(cells))
    pct = {s: f"{100 * n / m:.1f} %" if m else "no plan" for s, (n, m) in tot.items()}
    lines.append(f"{'all':38} {'':14} {'':10} {tot['off'][0]:>4}/{tot['off'][1]:<4}"
                 f" {'':8} {'':10} {tot['on'][0]:>4}/{tot['on'][1]:<4}")
    lines.append(f"tipped with the planned force: tolerance off {pct['off']}, "
                 f"on {pct['on']} (random trials; *: the nominal trial did not tip either; "
                 f"'re-check': the off design's re-check in the box)")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=10, help=f"sweep problems (of {len(SWEEP_SEEDS)})")
    ap.add_argument("-k", type=int, default=24, help="random perturbations per plan")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("-o", "--output", default="perturbation_trials.jsonl")
    ap.add_argument("--timeout", type=float, default=120.0, help="per solve (s)")
    ap.add_argument("--boxes", default=BOXES, help="position:yaw,... to try, largest first")
    ap.add_argument("--friction", default=FRICTION,
                    help="the boxes' friction range low:high, or none (the plan's own)")
    ap.add_argument("--only", default=None,
                    help="keys to run, comma-separated: sweep:8,example: (a ':' at the end: "
                         "every key it begins)")
    ap.add_argument("--summary-only", action="store_true")
    args = ap.parse_args()
    out = Path(args.output)
    recs = [json.loads(line) for line in out.read_text().splitlines()] if out.exists() else []
    if not args.summary_only:
        done = {r["key"] for r in recs}
        only = None if args.only is None else args.only.split(",")
        todo = [p for p in problems(args.n) if p[0] not in done
                and (only is None or any(p[0] == o or o.endswith(":") and p[0].startswith(o)
                                         for o in only))]
        with ProcessPoolExecutor(args.jobs) as pool, out.open("a") as f:
            futures = {pool.submit(run_problem, *p, args.k, args.timeout,
                                   boxes(args.boxes, args.friction)): p[0] for p in todo}
            for i, fut in enumerate(as_completed(futures), 1):
                try:
                    rec = fut.result()
                except Exception as exc:           # a worker that died: record and go on
                    rec = {"key": futures[fut], "off": {"status": "crashed"},
                           "error": repr(exc)}
                rec = rounded(rec)
                f.write(json.dumps(rec) + "\n")
                f.flush()
                os.fsync(f.fileno())
                recs.append(rec)
                said = [f"{s} {rec[s]['tipped']}/{len(rec[s]['trials'])}"
                        for s in ("off", "on") if "trials" in (rec.get(s) or {})]
                print(f"[{i}/{len(todo)}] {rec['key']}: off {rec['off']['status']}"
                      + (f", on {' / '.join(a['status'] for a in rec['on_attempts'])}"
                         if rec.get("on_attempts") else "")
                      + (f"; tipped {', '.join(said)}" if said else ""),
                      file=sys.stderr, flush=True)
    print(table(recs))


if __name__ == "__main__":
    main()
