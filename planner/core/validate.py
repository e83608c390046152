"""Small typed readers over YAML data that raise errors naming file, line and key.

Every input module (problem, domain, catalog, robot) reads through these, so each check and
each message is written once.
"""
from __future__ import annotations

import math
from typing import Any

from .errors import InputError
from .yamlio import KeyPath, Marks, did_you_mean


# The ranges in which the engine is accurate (its tolerances are absolute: 1e-9 m contact,
# 1 mm clearance, sums in float64), by quantity. Outside them a problem is bad input, not a
# problem to search: a 1e308 m plank overflowed the meshes, 1e12 m positions lose every
# millimetre to rounding, and 1e9 restarts run without end.
RANGES = {
    "size": (1e-3, 100.0, "m"),
    "position": (-1e4, 1e4, "m"),
    "mass": (1e-3, 1e7, "kg"),
    "density": (1.0, 1e5, "kg/m³"),
    "friction": (0.0, 10.0, ""),
    "gravity": (0.1, 100.0, "m/s²"),
    "angle": (-1e3, 1e3, "rad"),
    "length": (0.0, 1e3, "m"),
    # A placement error past half a metre or radian is another design, not an error in this
    # one (the lever laid down again would rest elsewhere on the fulcrum, if at all).
    "placement_error": (0.0, 0.5, "m"),
    "placement_yaw": (0.0, 0.5, "rad"),
    "goal": (1e-6, 1e7, ""),            # a goal's number: a force, a length, a mass, a slope
    "restarts": (1, 10_000, ""),
    "max_nodes": (1, 1_000_000, ""),
    "seed": (0, 2**32 - 1, ""),
}


def in_range(v: float, what: str, err) -> float:
    lo, hi, unit = RANGES[what]
    if not lo <= v <= hi:
        u = f" {unit}" if unit else ""
        raise err(f"must be within [{lo:g}, {hi:g}]{u} (the range of a {what} smplan handles "
                  f"accurately), got {v:g}")
    return v


class Reader:
    """A mapping in a YAML document, read key by key."""

    def __init__(self, data: Any, path: KeyPath, marks: Marks, cls: type[InputError]):
        self.marks, self.path, self.cls = marks, path, cls
        if not isinstance(data, dict):
            raise self.error(f"expected a mapping, got {type_name(data)}")
        self.data = data

    def error(self, message: str, key: Any = None) -> InputError:
        path = self.path + ((key,) if key is not None else ())
        return self.marks.error(path, message, self.cls)

    def only(self, allowed, required=()) -> None:
        for k in self.data:
            if k not in allowed:
                raise self.error(f"unknown key '{k}'{did_you_mean(k, allowed)}", k)
        for k in required:
            if k not in self.data:
                raise self.error(f"missing required key '{k}'")

    def has(self, key: str) -> bool:
        return key in self.data

    def sub(self, key: str) -> "Reader":
        return Reader(self.data[key], self.path + (key,), self.marks, self.cls)

    def items(self, key: str) -> list["Reader"]:
        seq = self.data[key]
        if not isinstance(seq, list):
            raise self.error(f"expected a list, got {type_name(seq)}", key)
        return [Reader(v, self.path + (key, i), self.marks, self.cls) for i, v in enumerate(seq)]

    def raw(self, key: str, default: Any = None) -> Any:
        return self.data.get(key, default)

    def str(self, key: str, default: str | None = None, choices=None) -> str:
        if key not in self.data:
            if default is None:
                raise self.error(f"missing required key '{key}'")
            return default
        v = self.data[key]
        if not isinstance(v, str):
            raise self.error(f"expected a string, got {type_name(v)}", key)
        if choices is not None and v not in choices:
            raise self.error(f"unknown value '{v}'{did_you_mean(v, choices)}; expected one of "
                             + ", ".join(choices), key)
        return v

    def bool(self, key: str, default: bool) -> bool:
        v = self.data.get(key, default)
        if not isinstance(v, bool):
            raise self.error(f"expected true or false, got {type_name(v)}", key)
        return v

    def int(self, key: str, default: int | None = None, minimum: int | None = None,
            within: str | None = None) -> int:
        if key not in self.data and default is not None:
            return default
        v = self.data.get(key)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"expected an integer, got {type_name(v)}", key)
        if minimum is not None and v < minimum:
            raise self.error(f"must be >= {minimum}, got {v}", key)
        if within is not None:
            in_range(v, within, lambda m: self.error(m, key))
        return v

    def number(self, key: str, default: float | None = None, positive: bool = False,
               nonnegative: bool = False, within: str | None = None) -> float:
        if key not in self.data:
            if default is None:
                raise self.error(f"missing required key '{key}'")
            return float(default)
        err = lambda m: self.error(m, key)  # noqa: E731
        v = check_number(self.data[key], err, positive, nonnegative)
        return in_range(v, within, err) if within is not None else v

    def vector(self, key: str, n: int | tuple[int, ...], positive: bool = False,
               within: str | None = None) -> tuple[float, ...]:
        v = self.data[key]
        ns = (n,) if isinstance(n, int) else n
        if not isinstance(v, list) or len(v) not in ns:
            want = " or ".join(str(k) for k in ns)
            raise self.error(f"expected a list of {want} numbers, got {short(v)}", key)
        out = []
        for i, x in enumerate(v):
            err = lambda m, i=i: self.marks.error(self.path + (key, i), m, self.cls)  # noqa: E731
            x = check_number(x, err, positive)
            out.append(in_range(x, within, err) if within is not None else x)
        return tuple(out)


def check_number(v: Any, err, positive: bool = False, nonnegative: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise err(f"expected a number, got {type_name(v)} {short(v)}")
    v = float(v)
    if not math.isfinite(v):
        raise err(f"must be finite, got {v}")
    if positive and v <= 0:
        raise err(f"must be > 0, got {v:g}")
    if nonnegative and v < 0:
        raise err(f"must be >= 0, got {v:g}")
    return v


def type_name(v: Any) -> str:
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean",
            int: "an integer", float: "a number", type(None): "nothing"}.get(type(v), type(v).__name__)


def short(v: Any) -> str:
    s = repr(v)
    return s if len(s) <= 40 else s[:37] + "..."
