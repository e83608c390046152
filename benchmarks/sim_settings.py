"""A lever plan's MuJoCo threshold under each of several simulator settings.

Tells the simulator's artefacts from the model's error: a threshold that moves when the time
step is halved or the push slowed is the simulator's. Per plan and setting, the smallest
force cap that tips the load, by bisection in 9 steps on [0.7, 1.5] × the planned force
(0.16 % of it), or "no tip" when even 1.5 × does not.

    python benchmarks/sim_settings.py PLAN.json [...] [--settings "as used" "1 ms step" ...]

A plan comes from ``smplan solve PROBLEM.yaml -o plan.json``; a sweep problem's from
``lever_sweep.problem(seed)`` solved the same way.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

# Module constants of ``planner.physics.simulate`` changed ("solref": the contacts' time
# constant), one setting each.
SETTINGS = {
    "as used": {},
    "as before 3cac6c6": {"TIMESTEP": 1e-3, "NOSLIP_ITERATIONS": 0},
    "without noslip": {"NOSLIP_ITERATIONS": 0},
    "1 ms step": {"TIMESTEP": 1e-3},
    "0.25 ms step": {"TIMESTEP": 2.5e-4},
    "half push speed": {"PUSH_SPEED": 0.025},
    "stiffer contacts": {"solref": 0.001},
}
STEPS = 9


class overridden:
    """Simulator settings changed for one measurement (module constants of ``simulate``,
    and ``solref``), restored afterwards."""

    def __init__(self, overrides):
        self.o = dict(overrides or {})

    def __enter__(self):
        from planner.physics import simulate as S
        self.saved = {k: getattr(S, k) for k in self.o if k != "solref"}
        for k, v in self.o.items():
            if k != "solref":
                setattr(S, k, v)
        if "solref" in self.o:
            self.build = S.build_xml
            ref = self.o["solref"]
            S.build_xml = lambda *a, **kw: self.build(*a, **kw).replace(
                'solref="0.002 1"', f'solref="{ref} 1"')
        return self

    def __exit__(self, *exc):
        from planner.physics import simulate as S
        for k, v in self.saved.items():
            setattr(S, k, v)
        if "solref" in self.o:
            S.build_xml = self.build


def threshold(plan: dict, overrides: dict) -> tuple[float | None, bool]:
    """The threshold (None: no tip at 1.5 ×) and whether it is only a bound (the load tipped
    at 0.7 × already: the threshold is at most that)."""
    from planner.physics import simulate as S
    with overridden(overrides):
        sim = S.LeverSim(plan)
        planned = S.planned_force(plan)
        lo, hi = 0.7 * planned, 1.5 * planned
        if not sim.run(hi).tipped:
            return None, False
        if sim.run(lo).tipped:
            return lo, True
        for _ in range(STEPS):
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if sim.run(mid).tipped else (mid, hi)
        return hi, False


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("plans", nargs="+", type=Path)
    ap.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    args = ap.parse_args()
    from planner.physics.simulate import planned_force
    for path in args.plans:
        plan = json.loads(path.read_text())
        planned = planned_force(plan)
        for name in args.settings:
            t0 = time.perf_counter()
            h, at_most = threshold(plan, SETTINGS[name])
            print(json.dumps({"plan": path.name, "setting": name, "planned_N": round(planned, 3),
                              "threshold_N": h and round(h, 3), "at_most": at_most,
                              "error": h and round(planned / h - 1, 4),
                              "s": round(time.perf_counter() - t0, 1)}), flush=True)


if __name__ == "__main__":
    main()
