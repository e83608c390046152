"""Plan files, ``smplan/plan@1``: written, read and checked against the schema, apart from
the plan's building (``plan``), so that reading one needs json and jsonschema only:
``smplan validate plan.json`` imported the search, the re-check and trimesh with it (1.8-2.0
s a command).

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
