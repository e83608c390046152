"""The stroke as a design constraint and a re-check, against a re-check only (issue 4 asked
which): the solved lever examples over three seeds, both ways, in one run.

    python benchmarks/stroke_placement.py [--seeds 3]

"Re-check only" is the built-in lever domain with its ``lever_stroke`` constraint cut out; the
full stroke is re-checked either way. One JSON record per example and mode to stdout.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.api import load, solve                   # noqa: E402
from planner.core.resources import domains_dir             # noqa: E402

EXAMPLES = ["krang_lever_50kg", "krang_lever_100kg", "pedestal_arm_lever",
            "prism_lever_mesh_log"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=120.0)
    args = ap.parse_args()
    text = (domains_dir() / "lever.yaml").read_text()
    cut = text[:text.index("      # The lever can finish the stroke")] + "\n" + \
        text[text.index("  - name: push"):]
    with tempfile.TemporaryDirectory() as d:
        recheck_only = Path(d) / "lever_recheck_only.yaml"
        recheck_only.write_text(cut)
        for name in EXAMPLES:
            path = ROOT / "examples" / f"{name}.yaml"
            for mode in ("design constraint + re-check", "re-check only"):
                data = yaml.safe_load(path.read_text())
                if mode == "re-check only":
                    data["domain"] = str(recheck_only)
                runs = []
                for seed in range(args.seeds):
                    t = time.monotonic()
                    out = solve(load(path, seed=seed, data=data), timeout_s=args.timeout)
                    runs.append({"seed": seed, "status": out.status.value,
                                 "time_s": round(time.monotonic() - t, 2),
                                 "restarts": out.plan["stats"]["restarts"]})
                print(json.dumps({"example": name, "mode": mode, "solved": sum(
                    r["status"] == "solved" for r in runs), "runs": runs}), flush=True)


if __name__ == "__main__":
    main()
