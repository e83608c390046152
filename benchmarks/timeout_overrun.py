"""How long `smplan solve --timeout T` takes as a whole command, on every example, and on
mutated copies of them (the fuzz test's kinds of mutation, drawn with a seeded generator).

    python benchmarks/timeout_overrun.py [--timeout 2] [--fuzzed N] [--seed S]

One process per problem (imports included: ``--timeout`` counts from the process's start);
prints the exit code, the wall time and its ratio to T. Never asserts on time: the machine
it runs on decides the figures.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
# The fuzz test's bases and odd values (tests/test_fuzz.py), for the mutated problems.
BASES = ("krang_lever_50kg", "stairs_two_step_window", "ramp_platform", "bridge_gap")
ODD = [None, True, "", "x", [], {}, [1, 2], {"a": 1}, 0, -1, 0.0, -0.0, 1e-300, 1e300,
       -1e300, math.inf, -math.inf, math.nan, 2**64, "1e5", 0.5, 2.0, 50.0, -3.5]


def _paths(v, prefix=()):
    """Every key path into a YAML value (tests/test_fuzz.py walks them the same way; not
    imported from there: a test module imports pytest's and hypothesis' machinery)."""
    yield prefix
    if isinstance(v, dict):
        for k, x in v.items():
            yield from _paths(x, prefix + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from _paths(x, prefix + (i,))


def mutated(rng: random.Random) -> tuple[str, str]:
    """(base name, file text): an example with one to three mutations."""
    name = rng.choice(BASES)
    d = yaml.safe_load((ROOT / "examples" / f"{name}.yaml").read_text())
    for _ in range(rng.randint(1, 3)):
        paths = [p for p in _paths(d) if p]
        if not paths:
            break
        path = rng.choice(paths)
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        how = rng.choice(["set", "delete", "unknown key"])
        if how == "set":
            parent[path[-1]] = rng.choice(ODD)
        elif how == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[rng.choice(["sede", "Mass", "pose2", "x_"])] = rng.choice(ODD)
    return name, yaml.safe_dump(d, sort_keys=False)


def _timed(path: Path, timeout: float) -> tuple[int, float]:
    t = time.monotonic()
    rc = subprocess.run([sys.executable, "-m", "planner.cli", "solve", str(path), "-q",
                         "--timeout", str(timeout), "-o", os.devnull],
                        capture_output=True).returncode
    return rc, time.monotonic() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=float, default=2.0)
    ap.add_argument("--fuzzed", type=int, default=0, help="mutated problems to run as well")
    ap.add_argument("--seed", type=int, default=0, help="of the mutations")
    args = ap.parse_args()
    worst = {"example": 0.0, "fuzzed": 0.0}
    for path in sorted((ROOT / "examples").glob("*.yaml")):
        rc, wall = _timed(path, args.timeout)
        worst["example"] = max(worst["example"], wall)
        print(json.dumps({"example": path.stem, "exit": rc, "wall_s": round(wall, 3),
                          "of_timeout": round(wall / args.timeout, 3)}), flush=True)
    rng = random.Random(args.seed)
    codes: dict[int, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.fuzzed):
            base, text = mutated(rng)
            path = Path(tmp) / f"fuzzed_{k}.yaml"
            path.write_text(text)
            rc, wall = _timed(path, args.timeout)
            codes[rc] = codes.get(rc, 0) + 1
            worst["fuzzed"] = max(worst["fuzzed"], wall)
            print(json.dumps({"fuzzed": k, "base": base, "exit": rc, "wall_s": round(wall, 3),
                              "of_timeout": round(wall / args.timeout, 3)}), flush=True)
    print(json.dumps({"timeout_s": args.timeout, "worst_wall_s": round(max(worst.values()), 3),
                      "worst_example_s": round(worst["example"], 3),
                      "worst_fuzzed_s": round(worst["fuzzed"], 3) if args.fuzzed else None,
                      "fuzzed_exit_codes": {str(k): v for k, v in sorted(codes.items())}}))


if __name__ == "__main__":
    main()
