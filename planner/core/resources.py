"""Where the built-in domains, objects and robots live, installed or in a source checkout."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

# The planner package's folder (this module is planner/core/resources.py).
_PACKAGE = Path(str(resources.files("planner"))).resolve()


def _builtin(kind: str) -> Path:
    # A wheel installs domains/ and objects/ as planner/_builtin/{domains,objects}
    # (see pyproject.toml); a source checkout has them beside planner/.
    installed = _PACKAGE / "_builtin" / kind
    if installed.is_dir():
        return installed
    return _PACKAGE.parent / kind


def domains_dir() -> Path:
    return _builtin("domains")


def objects_dir() -> Path:
    return _builtin("objects")


def robots_dir() -> Path:
    return _PACKAGE / "robots"


def schema_path(name: str) -> Path:
    return _PACKAGE / "schema" / name


def builtin_names(folder: Path) -> list[str]:
    return sorted(p.stem for p in folder.glob("*.yaml"))
