"""YAML reading with line numbers, so every input error can say where it is.

``load_yaml`` returns plain Python data plus a ``Marks`` table mapping a key path such as
``("objects", 2, "mass")`` to its 1-based line. Only the safe loader is used: libyaml's
(``CSafeLoader``: the same resolver, its parser in C) where PyYAML was built with it, which
composes the shipped YAML files 15x faster than the pure-Python ``SafeLoader``; that one
where it was not, and for the message of a broken file.
"""
from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

import yaml

from .errors import InputError

KeyPath = tuple[Any, ...]


class Marks:
    """Line numbers of the keys and items of one YAML document."""

    def __init__(self, file: str):
        self.file = file
        self._lines: dict[KeyPath, int] = {}

    def line(self, path: KeyPath) -> int | None:
        # Fall back to the nearest enclosing node that has a line.
        while path:
            if path in self._lines:
                return self._lines[path]
            path = path[:-1]
        return self._lines.get(())

    def error(self, path: KeyPath, message: str, cls: type[InputError] = InputError) -> InputError:
        return cls(message, file=self.file, line=self.line(path), key=format_path(path) or None)


def format_path(path: KeyPath) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def did_you_mean(word: str, choices) -> str:
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _convert(node: yaml.Node, path: KeyPath, marks: Marks) -> Any:
    marks._lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for knode, vnode in node.value:
            key = yaml.SafeLoader.construct_scalar(_SCALAR_LOADER, knode) if isinstance(
                knode, yaml.ScalarNode) else None
            if not isinstance(key, str):
                raise InputError("mapping keys must be plain strings", file=marks.file,
                                 line=knode.start_mark.line + 1, key=format_path(path) or None)
            if key in out:
                raise InputError(f"duplicate key '{key}'", file=marks.file,
                                 line=knode.start_mark.line + 1, key=format_path(path + (key,)))
            marks._lines[path + (key,)] = knode.start_mark.line + 1
            out[key] = _convert(vnode, path + (key,), marks)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(n, path + (i,), marks) for i, n in enumerate(node.value)]
    return _SCALAR_LOADER.construct_object(node, deep=True)


_SCALAR_LOADER = yaml.SafeLoader("")
_COMPOSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml(path: Path, cls: type[InputError] = InputError) -> tuple[Any, Marks]:
    """Read one YAML document; raise ``cls`` (an InputError) for unreadable or broken files."""
    name = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise cls("file not found", file=name) from None
    except OSError as exc:
        raise cls(f"cannot read file: {exc.strerror}", file=name) from None
    if b"\x00" in raw[:8192]:
        raise cls("binary file, expected YAML text", file=name)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise cls(f"not UTF-8 text (byte {exc.start})", file=name) from None
    marks = Marks(name)
    try:
        try:
            node = yaml.compose(text, Loader=_COMPOSER)
        except yaml.YAMLError:
            # libyaml's messages say less (no alias's name, no offending character): the
            # Python loader, on the rare broken file, says what is wrong.
            node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        raise cls(f"broken YAML: {exc.problem or exc.context}",
                  file=name, line=mark.line + 1 if mark else None) from None
    except yaml.reader.ReaderError as exc:
        ch = exc.character if isinstance(exc.character, int) else ord(exc.character or "?")
        raise cls(f"broken YAML: character #x{ch:04x} is not allowed in YAML text", file=name,
                  line=text[:exc.position].count("\n") + 1) from None
    except yaml.YAMLError as exc:
        raise cls("broken YAML: " + " ".join(str(exc).split()), file=name) from None
    if node is None:
        raise cls("empty file", file=name)
    try:
        data = _convert(node, (), marks)
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark
        raise cls(f"unsupported YAML value: {exc.problem}", file=name,
                  line=mark.line + 1 if mark else None) from None
    return data, marks
