"""How long `smplan solve --timeout T` takes as a whole command, on every example.

    python benchmarks/timeout_overrun.py [--timeout 2]

One process per example (imports included: ``--timeout`` counts from the process's start);
prints the exit code, the wall time and its ratio to T. Never asserts on time: the machine
it runs on decides the figures.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=float, default=2.0)
    args = ap.parse_args()
    worst = 0.0
    for path in sorted((ROOT / "examples").glob("*.yaml")):
        t = time.monotonic()
        rc = subprocess.run([sys.executable, "-m", "planner.cli", "solve", str(path), "-q",
                             "--timeout", str(args.timeout), "-o", os.devnull],
                            capture_output=True).returncode
        wall = time.monotonic() - t
        worst = max(worst, wall)
        print(json.dumps({"example": path.stem, "exit": rc, "wall_s": round(wall, 3),
                          "of_timeout": round(wall / args.timeout, 3)}), flush=True)
    print(json.dumps({"timeout_s": args.timeout, "worst_wall_s": round(worst, 3)}))


if __name__ == "__main__":
    main()
