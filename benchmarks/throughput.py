"""Throughput of `smplan bench` with --jobs 2 against --jobs 1 on the same 100-job suite,
measured in one run (fresh results files each time).

    python benchmarks/throughput.py [--suite benchmarks/suites/lever_100.yaml]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(suite: Path, jobs: int, out: Path) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, str(ROOT / "cli.py"), "-q", "bench", str(suite), "-o",
                    str(out), "-j", str(jobs), "--no-plots"], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default=str(ROOT / "benchmarks" / "suites" / "lever_100.yaml"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        t1 = run(Path(args.suite), 1, Path(d) / "one.jsonl")
        t2 = run(Path(args.suite), 2, Path(d) / "two.jsonl")
        jobs = len((Path(d) / "one.jsonl").read_text().splitlines())
    print(json.dumps({"suite": Path(args.suite).name, "jobs": jobs, "jobs1_s": t1, "jobs2_s": t2,
                      "throughput_ratio": t1 / t2}))


if __name__ == "__main__":
    main()
