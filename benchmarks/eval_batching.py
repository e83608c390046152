"""What evaluating LM's restarts together would save: a node's residuals and Jacobian at B
points in one CasADi map call against B calls, on the models a solve runs LM on.

    python benchmarks/eval_batching.py [EXAMPLE.yaml] [--batch 8] [--models 40] [--reps 20]

Solves the example (default: the weak arm's, whose search is mostly LM runs that fail),
keeping the first start of each distinct model LM ran on; then, for each of the first
``--models`` of them, times (r, J) and r alone at ``--batch`` points near that start, one
call a point (``_Compiled.J`` / ``.r``, as LM calls them) and in one serial map call
through a bound buffer, and checks that the two give the same numbers to the last bit.
Prints one line a model and the sums. Never asserts on time.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.api import load, solve            # noqa: E402
from planner.core.buffers import bound         # noqa: E402
import planner.search.solve as search_solve     # noqa: E402


def models_of(example: Path, limit: int) -> list:
    """(compiled model, LM's first start on it) for the distinct models a solve ran LM on."""
    starts: dict[int, tuple] = {}
    lm = search_solve._lm

    def spy(comp, x0, *args, **kw):
        if len(starts) < limit:
            starts.setdefault(id(comp), (comp, np.array(x0, float)))
        return lm(comp, x0, *args, **kw)
    search_solve._lm = spy
    try:
        solve(load(example, 0))
    finally:
        search_solve._lm = lm
    return list(starts.values())


def timed(f, reps: int) -> float:
    t = time.perf_counter()
    for _ in range(reps):
        f()
    return time.perf_counter() - t


def compare(comp, x0: np.ndarray, batch: int, reps: int) -> dict:
    n, m = comp.n, comp.m
    X = x0 + 1e-3 * np.random.default_rng(0).normal(size=(batch, n))

    def one_by_one(kind):
        for x in X:
            comp._x = comp._x_r = None          # no cached evaluation
            comp.J(x) if kind == "J" else comp.r(x)
    xs, ps = np.zeros(batch * n), np.tile(comp._pbuf, batch)
    r_out, J_out = np.zeros(batch * m), np.zeros(batch * m * n)
    # The buffers must outlive their runs (``bound``): held until the timing is done.
    buf_rj, run_rj = bound(comp.f.map(batch, "serial"), (xs, ps), (r_out, J_out))
    r_only = np.zeros(batch * m)
    buf_r, run_r = bound(comp._r.map(batch, "serial"), (xs, ps), (r_only,))

    def mapped(run, out, per):
        xs[:] = X.ravel()                       # (batch, n) rows are CasADi's (n, batch)
        run()
        return [out[b * per:(b + 1) * per] for b in range(batch)]
    Js = mapped(run_rj, J_out, m * n)
    same = all(np.array_equal(comp.J(x)[:m], J.reshape(n, m).T * comp.w[:, None])
               for x, J in zip(X, Js))
    rs = mapped(run_r, r_only, m)
    same = same and all(np.array_equal(comp.r(x)[:m], r * comp.w) for x, r in zip(X, rs))
    out = {"n": n, "m": m, "same": same,
           "J": timed(lambda: one_by_one("J"), reps), "r": timed(lambda: one_by_one("r"), reps),
           "J_map": timed(lambda: mapped(run_rj, J_out, m * n), reps),
           "r_map": timed(lambda: mapped(run_r, r_only, m), reps)}
    del buf_rj, buf_r
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("example", nargs="?", type=Path,
                    default=ROOT / "examples" / "weak_arm_torque_bound.yaml")
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--models", type=int, default=40)
    ap.add_argument("--reps", type=int, default=20)
    args = ap.parse_args()
    tot = dict.fromkeys(("J", "J_map", "r", "r_map"), 0.0)
    per = args.batch * args.reps
    for comp, x0 in models_of(args.example, args.models):
        c = compare(comp, x0, args.batch, args.reps)
        for k in tot:
            tot[k] += c[k]
        print(f"n={c['n']:3d} m={c['m']:5d}  (r, J) {c['J'] / per * 1e6:6.0f} µs a point, "
              f"mapped {c['J_map'] / per * 1e6:6.0f}  r {c['r'] / per * 1e6:6.0f}, "
              f"mapped {c['r_map'] / per * 1e6:6.0f}  same numbers: {c['same']}")
    print("sums (s): " + ", ".join(f"{k} {v:.3f}" for k, v in tot.items()) +
          f"; mapped / one by one: (r, J) {tot['J_map'] / tot['J']:.2f}, "
          f"r {tot['r_map'] / tot['r']:.2f}")


if __name__ == "__main__":
    main()
