"""Every example's plan against a saved set: the same bytes apart from timings.

    python benchmarks/compare_plans.py SAVED_DIR            # compare
    python benchmarks/compare_plans.py SAVED_DIR --write    # record them first

Solves each ``examples/*.yaml`` as ``smplan solve FILE --seed 0 -q -o OUT`` (one process
each, exit codes 0, 10 and 12 are outcomes, not failures) and compares the plan JSON with
``SAVED_DIR/NAME.json``, ignoring only what the clock decides: ``stats.time_s`` and the
``*_s`` keys of any ``timings`` block. Exits 1 listing every difference (example, key path,
before, after), for a change meant to leave plans as they were (moving code, computing the
same thing once instead of three times).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUTCOMES = (0, 10, 12)


def timing(path: tuple) -> bool:
    return path == ("stats", "time_s") or (
        len(path) >= 2 and path[-2] == "timings" and str(path[-1]).endswith("_s"))


def differences(a, b, path: tuple = ()) -> list[tuple[tuple, object, object]]:
    if timing(path):
        return []
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                if not timing(path + (k,)):
                    out.append((path + (k,), a.get(k, "<absent>"), b.get(k, "<absent>")))
                continue
            out += differences(a[k], b[k], path + (k,))
        if list(a) != list(b) and not out:
            out.append((path, "key order " + ",".join(a), "key order " + ",".join(b)))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, path + (i,))]
    if type(a) is not type(b) or a != b:
        return [(path, a, b)]
    return []


def solve(example: Path, out: Path) -> int:
    # The path as given is written into the plan (``problem.file``): relative, as from the
    # repository's root.
    return subprocess.run([sys.executable, "-m", "planner.cli", "solve",
                           str(example.relative_to(ROOT)),
                           "--seed", "0", "-q", "-o", str(out)], cwd=ROOT).returncode


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("saved", type=Path)
    ap.add_argument("--write", action="store_true", help="record the plans into SAVED")
    args = ap.parse_args()
    failed = []
    examples = sorted((ROOT / "examples").glob("*.yaml"))
    if args.write:
        args.saved.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for ex in examples:
            saved = args.saved / f"{ex.stem}.json"
            out = saved if args.write else Path(tmp) / saved.name
            rc = solve(ex, out)
            if rc not in OUTCOMES:
                failed.append(f"{ex.stem}: exit {rc}")
                continue
            if args.write:
                print(f"{ex.stem}: exit {rc}, written")
                continue
            if not saved.is_file():
                failed.append(f"{ex.stem}: no saved plan {saved}")
                continue
            before, after = json.loads(saved.read_text()), json.loads(out.read_text())
            diff = differences(before, after)
            for path, a, b in diff:
                failed.append(f"{ex.stem}: {'.'.join(map(str, path)) or '<top>'}: {a!r} -> {b!r}")
            print(f"{ex.stem}: exit {rc}, " + (f"{len(diff)} differences" if diff
                                                 else "same apart from timings"))
    if failed:
        print("\n".join(failed), file=sys.stderr)
        sys.exit(1)
    if not args.write:
        print(f"all {len(examples)} plans the same apart from timings")


if __name__ == "__main__":
    main()
