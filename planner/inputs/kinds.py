"""Which of smplan's input files a file is, by its format key, read without loading it: so
that checking a domain, object or robot file imports only that file's loader, not the
problem's (whose objects' meshes need trimesh)."""
from __future__ import annotations

from pathlib import Path

from ..core.errors import InputError
from ..core.yamlio import load_yaml

KINDS = {"smplan": "problem", "smplan_domain": "domain", "smplan_object": "object",
         "smplan_robot": "robot"}


def input_kind(path: Path) -> str:
    """"problem", "domain", "object" or "robot"; InputError for a file that is none."""
    data, _ = load_yaml(path, InputError)
    if isinstance(data, dict):
        for key, kind in KINDS.items():
            if key in data:
                return kind
    raise InputError("not a smplan file: expected one of the keys "
                     + ", ".join(KINDS), file=str(path))
