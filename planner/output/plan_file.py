"""Plan files, ``smplan/plan@1``: written, read, checked against the schema and summed up in
a line, apart from the plan's building (``plan``), so that reading one needs json and
jsonschema only: ``smplan validate plan.json`` imported the search, the re-check and trimesh
with it (1.8-2.0 s a command).

Floats are rounded to 10 significant digits, and magnitudes below ROUND_OFF written as 0
(``round_floats``; why in ``plan``'s docstring).
"""
from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np

from ..core.errors import PlanFileError
from ..core.resources import schema_path

FORMAT = "smplan/plan@1"


def force_line(mechanics: dict) -> str:
    """The hand force in a line (the summary, the picture's caption): at lift-off, and where
    the plan follows a stroke, its peak, which is what the limit is held against (a 50 kg
    design's 44 N at lift-off rises to 85 N where the slot's ceiling takes over)."""
    m, fmax = mechanics, mechanics["max_hand_force_N"]
    peak = (m.get("stroke") or {}).get("peak_hand_force_N")
    if peak is None:
        return (f"hand force {m['hand_force_N']:.1f} N of {fmax:.0f} N "
                f"(margin {100 * m['force_margin']:.0f} %)")
    return (f"hand force {m['hand_force_N']:.1f} N at lift-off, peak {peak:.1f} N of "
            f"{fmax:.0f} N (margin {100 * (fmax - peak) / fmax:.0f} %)")


ROUND_OFF = 1e-9


def round_floats(v, digits: int = 10):
    if isinstance(v, float):
        if not np.isfinite(v):
            return None
        if abs(v) < ROUND_OFF:
            return 0.0
        r = float(f"{v:.{digits}g}")
        return 0.0 if r == 0 else r
    if isinstance(v, (np.floating, np.integer)):
        return round_floats(v.item(), digits)
    if isinstance(v, dict):
        return {k: round_floats(x, digits) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [round_floats(x, digits) for x in v]
    return v


def dumps(plan: dict) -> str:
    return json.dumps(plan, indent=2) + "\n"


def schema() -> dict:
    return json.loads(schema_path("plan.schema.json").read_text())


def read_plan(path: Path) -> dict:
    name = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise PlanFileError(f"cannot read plan: {exc.strerror}", file=name) from None
    try:
        plan = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        line = getattr(exc, "lineno", None)
        raise PlanFileError(f"not valid JSON: {getattr(exc, 'msg', exc)}", file=name,
                            line=line) from None
    validate_plan(plan, name)
    return plan


def validate_plan(plan: dict, name: str = "<plan>") -> None:
    errors = sorted(jsonschema.Draft202012Validator(schema()).iter_errors(plan),
                    key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        key = ".".join(str(p) for p in e.absolute_path) or None
        raise PlanFileError(f"does not match {FORMAT}: {e.message}", file=name, key=key)
