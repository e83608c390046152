"""The object catalog: ``objects/*.yaml`` entries that problem objects refer to with ``from:``."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..core.errors import CatalogError
from ..core.resources import builtin_names, objects_dir
from ..core.validate import Reader
from ..core.yamlio import load_yaml

SHAPES = ("box", "prism", "cylinder", "mesh")

# Keys an object may carry, in a catalog entry and (with more) in a problem file.
SHAPE_KEYS = ("shape", "size", "mass", "density", "com", "file", "friction")
SIZE_LEN = {"box": 3, "prism": 3, "cylinder": 2, "mesh": (0,)}


@dataclass(frozen=True)
class CatalogEntry:
    name: str
    description: str
    file: Path
    fields: dict          # the SHAPE_KEYS present, validated, with `file` made absolute
    lines: dict           # key -> line in the entry file, for messages


def read_shape_fields(r: Reader, base_dir: Path) -> dict:
    """Validate the shape keys present in ``r``; mesh files are resolved against base_dir."""
    out: dict = {}
    if r.has("shape"):
        out["shape"] = r.str("shape", choices=SHAPES)
    for key in ("mass", "density"):
        if r.has(key):
            out[key] = r.number(key, positive=True, within=key)
    if r.has("friction"):
        out["friction"] = r.number("friction", nonnegative=True, within="friction")
    if r.has("com"):
        out["com"] = r.vector("com", 3, within="position")
    if r.has("size"):
        shape = out.get("shape")
        n = SIZE_LEN.get(shape, (2, 3)) if shape != "mesh" else (1, 2, 3)
        out["size"] = r.vector("size", n, positive=True, within="size")
    if r.has("file"):
        raw = r.str("file")
        path = Path(raw)
        if not path.is_absolute():
            path = (base_dir / path).resolve()
            if not path.is_relative_to(base_dir.resolve()):
                raise r.error(f"mesh path '{raw}' leaves the folder of {r.marks.file}; "
                              "give an absolute path to use a file outside it", "file")
        if not path.is_file():
            raise r.error(f"mesh file not found: {raw}", "file")
        out["file"] = path
    return out


def load_entry(path: Path) -> CatalogEntry:
    data, marks = load_yaml(path, CatalogError)
    r = Reader(data, (), marks, CatalogError)
    r.only(("smplan_object", "name", "description") + SHAPE_KEYS, required=("smplan_object", "shape"))
    if r.int("smplan_object") != 1:
        raise r.error("unsupported object format; this smplan reads format 1", "smplan_object")
    fields = read_shape_fields(r, path.parent)
    if fields["shape"] == "mesh" and "file" not in fields:
        raise r.error("a mesh object needs 'file'")
    if fields["shape"] != "mesh" and "size" not in fields:
        raise r.error(f"a {fields['shape']} needs 'size'")
    if "mass" not in fields and "density" not in fields:
        raise r.error("give 'mass' or 'density'")
    name = r.str("name", default=path.stem)
    lines = {k: marks.line((k,)) for k in data}
    return CatalogEntry(name, r.str("description", default=""), path, fields, lines)


@lru_cache(maxsize=None)
def builtin_catalog() -> dict[str, CatalogEntry]:
    return {n: load_entry(objects_dir() / f"{n}.yaml") for n in builtin_names(objects_dir())}
