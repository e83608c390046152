"""Small typed readers over YAML data that raise errors naming file, line and key.

Every input module (problem, domain, catalog, robot) reads through these, so each check and
each message is written once.
"""
from __future__ import annotations

import math
from typing import Any

from .errors import InputError
from .yamlio import KeyPath, Marks, did_you_mean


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

    def int(self, key: str, default: int | None = None, minimum: int | None = None) -> int:
        if key not in self.data and default is not None:
            return default
        v = self.data.get(key)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"expected an integer, got {type_name(v)}", key)
        if minimum is not None and v < minimum:
            raise self.error(f"must be >= {minimum}, got {v}", key)
        return v

    def number(self, key: str, default: float | None = None, positive: bool = False,
               nonnegative: bool = False) -> float:
        if key not in self.data:
            if default is None:
                raise self.error(f"missing required key '{key}'")
            return float(default)
        return check_number(self.data[key], lambda m: self.error(m, key), positive, nonnegative)

    def vector(self, key: str, n: int | tuple[int, ...], positive: bool = False) -> tuple[float, ...]:
        v = self.data[key]
        ns = (n,) if isinstance(n, int) else n
        if not isinstance(v, list) or len(v) not in ns:
            want = " or ".join(str(k) for k in ns)
            raise self.error(f"expected a list of {want} numbers, got {short(v)}", key)
        return tuple(check_number(x, lambda m, i=i: self.marks.error(
            self.path + (key, i), m, self.cls), positive) for i, x in enumerate(v))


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
