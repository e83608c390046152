"""The lever model's force curve over the stroke against MuJoCo's, contact by contact.

For each solved lever plan: the model's stroke step by step (``stroke.trace``: the hand force,
the tip contact — the slot's front edge or its ceiling —, the tip's normal force and friction,
the fulcrum's force and contact point) and a slow MuJoCo push (``simulate.LeverSim``'s servo,
its force cap high enough that it never binds, so the force it applies is the force the push
needs at each moment) recording the servo's force and the contact forces MuJoCo reports at the
tip, the fulcrum and the ground against the load's tilt. The threshold by bisection
(``LeverSim.threshold``) is recorded beside them; ``--convergence`` repeats it at half the push
speed, half the time step and stiffer contacts, to tell the simulator's artefacts from the
model's error.

    python benchmarks/force_curve.py PLAN.json [...] [-o curves.json] [--plot docs/force_curve.png]
        [--convergence]

A plan comes from ``smplan solve PROBLEM.yaml -o plan.json``; a sweep problem's from
``lever_sweep.problem(seed)`` solved the same way.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from sim_settings import SETTINGS, overridden  # noqa: E402

# Samples of the MuJoCo push kept per second of simulated time.
RECORD_HZ = 100


def model_curve(plan: dict) -> dict:
    """The model's stroke of a plan step by step, from its numbers (as the re-check reads
    them): per step the tilt, the hand force, the tip contact's kind and point, the tip's
    normal force and friction (on the load), and the fulcrum's force on the lever."""
    from planner.checks.scene import Scene
    from planner.checks.verify import lever_setup
    from planner.physics.stroke import trace
    sc = Scene(plan)
    use = next(u for u in plan["design"]["constraints"] if u["template"] == "lever_moment")
    setup = lever_setup(sc, use["args"])[0]
    steps, failure, _ = trace(setup)
    rows = []
    for x in steps:
        st = x["st"]
        F_A, n = np.asarray(st["F_A"], float), np.asarray(x["n"], float)
        N = float(st["N_tip"])
        rows.append({"tilt": x["theta"], "F": x["F"], "kind": "ceiling" if x["ceiling"] else
                     "edge", "A": list(map(float, x["A"])), "C": list(map(float, x["C"])),
                     "tip_normal_N": N, "tip_friction_N": float(np.linalg.norm(F_A - N * n)),
                     "fulcrum_normal_N": float(st["R_n"]), "fulcrum_tangent_N": float(st["R_t"])})
    return {"steps": rows, "failure": failure, "mu_tip": setup.q.mu_tip,
            "mu_fulcrum": setup.q.mu_fulcrum}


def _pairs(sim) -> dict:
    m = sim.model
    names = {i: m.body(i).name for i in range(m.nbody)}
    lever = names[sim.lever_id]
    load = sim.load
    fulcrum = next(n for i, n in names.items() if i and n not in (lever, load))
    # (on, from): the contact forces recorded, each as the force on the first body.
    return {"tip": (load, lever), "fulcrum": (lever, fulcrum), "load_ground": (load, "world"),
            "fulcrum_ground": (fulcrum, "world")}


def _contacts(sim, pairs) -> dict:
    """Per recorded pair: the total force (world) on its first body, the normal and tangential
    parts summed over the pair's contacts, the force-weighted contact point, how many."""
    import mujoco
    m, d = sim.model, sim.data
    out = {k: {"F": np.zeros(3), "fn": 0.0, "ft": 0.0, "p": np.zeros(3), "n": 0}
           for k in pairs}
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        b1, b2 = m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name
        for k, (on, frm) in pairs.items():
            if {b1, b2} != {on, frm}:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            frame = c.frame.reshape(3, 3)
            # mj_contactForce is the force of geom1 on geom2 in the contact frame (rows:
            # normal from geom1 to geom2, then the two tangents).
            f = frame.T @ f6[:3] * (1.0 if b2 == on else -1.0)
            o = out[k]
            o["F"] += f
            o["fn"] += abs(float(f6[0]))
            o["ft"] += float(np.hypot(f6[1], f6[2]))
            o["p"] += abs(float(f6[0])) * np.asarray(c.pos)
            o["n"] += 1
    for o in out.values():
        o["p"] = o["p"] / o["fn"] if o["fn"] > 0 else None
    return out


def sim_curve(plan: dict, cap_N: float, overrides=None) -> dict:
    """One slow MuJoCo push (``LeverSim.run``) with the servo's force capped at ``cap_N``:
    per record the time, the load's tilt, the lever's turn, the servo's force and the
    contacts (``_contacts``)."""
    from planner.physics import simulate as S
    with overridden(overrides):
        sim = S.LeverSim(plan)
        pairs = _pairs(sim)
        every = max(1, int(1.0 / (RECORD_HZ * S.TIMESTEP)))
        rows, x0 = [], []

        def observe(t: float, tilt: float, F: float) -> None:
            x = sim.data.xmat[sim.lever_id].reshape(3, 3)[:, 0].copy()
            if not x0:
                x0.append(x)             # the lever's axis where the push starts
            if round(t / S.TIMESTEP) % every:
                return
            c = _contacts(sim, pairs)
            rows.append({"t": t, "tilt": tilt, "F": F,
                         "lever_turn": float(np.arccos(np.clip(x @ x0[0], -1.0, 1.0))),
                         "contacts": {k: {"F": v["F"].tolist(), "fn": v["fn"], "ft": v["ft"],
                                          "n": v["n"], "p": None if v["p"] is None
                                          else v["p"].tolist()} for k, v in c.items()}})

        run = sim.run(cap_N, observe=observe)
    return {"rows": rows, "tilt_needed": sim.tilt_needed, "tipped": run.tipped}


def threshold(plan: dict, overrides=None) -> float | None:
    from planner.physics import simulate as S
    with overridden(overrides):
        return S.LeverSim(plan).threshold(S.planned_force(plan))


# The settings of ``--convergence`` (``sim_settings.SETTINGS``): each changes one.
CONVERGENCE = ("as used", "half push speed", "0.25 ms step", "stiffer contacts")


def measure(path: Path, convergence: bool) -> dict:
    from planner.physics.simulate import planned_force
    plan = json.loads(path.read_text())
    planned = planned_force(plan)
    rec = {"plan": path.name, "name": plan["problem"]["name"], "planned_N": planned,
           "model": model_curve(plan),
           "sim": sim_curve(plan, 3.0 * planned)}
    rec["threshold_N"] = {k: threshold(plan, SETTINGS[k])
                          for k in (CONVERGENCE if convergence else ("as used",))}
    return rec


def plot(recs: list[dict], out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(recs)
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.4 * rows), squeeze=False)
    for ax, r in zip(axes.ravel(), recs):
        ms = r["model"]["steps"]
        t = np.array([x["tilt"] for x in ms])
        F = np.array([x["F"] for x in ms])
        ceil = np.array([x["kind"] == "ceiling" for x in ms])
        sr = r["sim"]["rows"]
        st = np.array([x["tilt"] for x in sr])
        sF = np.array([x["F"] for x in sr])
        ax.plot(st, sF, "-", color="tab:orange", lw=0.8, label="MuJoCo: servo force")
        ax.plot(t, F, "-", color="tab:blue", lw=1.2, label="model")
        ax.plot(t[ceil], F[ceil], "s", color="tab:blue", ms=2.5, label="model, on the ceiling")
        thr = r["threshold_N"]["as used"]
        if thr:
            ax.axhline(thr, color="tab:orange", ls="--", lw=1, label="MuJoCo threshold")
        ax.axhline(r["planned_N"], color="tab:blue", ls=":", lw=1, label="planned (model peak)")
        ax.set(title=r["name"], xlabel="load tilt (rad)", ylabel="hand force (N)",
               xlim=(0, r["sim"]["tilt_needed"] * 1.02), ylim=(0, 1.25 * max(F.max(), 1)))
        ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    axes.ravel()[0].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("plans", nargs="+", type=Path)
    ap.add_argument("-o", "--output", type=Path, default=None, help="write the curves here")
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--convergence", action="store_true")
    args = ap.parse_args()
    recs = []
    for p in args.plans:
        rec = measure(p, args.convergence)
        recs.append(rec)
        peak = max(x["F"] for x in rec["sim"]["rows"])
        print(json.dumps({"plan": rec["name"], "planned_N": round(rec["planned_N"], 2),
                          "sim_peak_servo_N": round(peak, 2),
                          "threshold_N": {k: v and round(v, 2)
                                          for k, v in rec["threshold_N"].items()}}),
              flush=True)
    if args.output:
        args.output.write_text(json.dumps(recs))
    if args.plot:
        plot(recs, args.plot)


if __name__ == "__main__":
    main()
