"""``smplan scene`` as one library call: recognise, write, validate, draw."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ..api import load
from .cloud import ScanError, parse_pose
from .match import catalog
from .picture import draw
from .scene import Scene, SceneSettings, recognise
from .writer import Request, parse_assignments, problem_text

@dataclass(frozen=True)
class Result:
    scene: Scene
    text: str
    missing: tuple[str, ...]
    summary: str


def run(scans: list[Path], cameras, domain: str, goals, catalogs, density, fixed, sets,
        robot: str | None, seed: int, output: Path | None, png: Path | None,
        command: str = "") -> Result:
    poses = [parse_pose(c) for c in cameras] if cameras else [None] * len(scans)
    entries = catalog([Path(c) for c in catalogs])
    settings = SceneSettings(density=density, fixed=tuple(fixed))
    scene = recognise(scans, poses, entries, seed, settings)
    name = output.stem if output else scans[0].stem
    req = Request(name, domain, robot, seed, parse_assignments(goals, "--goal"),
                  parse_assignments(sets, "--set"), command)
    text, missing = problem_text(scene, req)
    if not missing:
        # The file must be one that `smplan validate` accepts: load it as the solver would.
        where = output if output else Path.cwd() / f"{name}.yaml"
        load(where, data=yaml.safe_load(text))
    if output:
        output.write_text(text)
    if png:
        draw(scene, png, np.random.default_rng(seed), f"{', '.join(s.name for s in scans)}: "
             f"{len(scene.found)} objects")
    matched = sum(1 for f in scene.found if f.match)
    summary = (f"{', '.join(str(s) for s in scans)}: {len(scene.cloud):,} points, "
               f"{len(scene.found)} objects ({matched} from the catalog: "
               + ", ".join(f"{f.name}" + (f" = {f.match.entry.name}" if f.match else "")
                           for f in scene.found)
               + f") in {scene.timings['total_s']:.2f} s")
    for w in scene.left_out:
        summary += f"\n  warning: {w}"
    if missing:
        summary += ("\n  still needs a value: " + ", ".join(missing)
                    + " (smplan validate refuses the file until then)")
    elif output:
        summary += f"\n  wrote {output} (a valid problem file)"
    return Result(scene, text, tuple(missing), summary)


__all__ = ["Result", "run", "ScanError"]
