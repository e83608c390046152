"""The exception hierarchy for bad input. Ordinary planning failure is a status, never these."""
from __future__ import annotations

# Control characters a file's own values may carry into a message (a key or value quoted in
# it), written as escapes so that the message stays one line a terminal shows as it is.
# (C0 and C1 controls, and the Unicode line and paragraph separators.)
_ESCAPES = ({c: f"\\x{c:02x}" for c in [*range(0x20), *range(0x7f, 0xa0)]}
            | {0x2028: "\\u2028", 0x2029: "\\u2029", 0x0a: "\\n", 0x0d: "\\r", 0x09: "\\t"})


class InputError(Exception):
    """Bad input: a file that cannot be read, parsed or validated.

    The message names the file, the line (when known) and the key, e.g.
    ``examples/x.yaml:12: objects[2].mass: must be > 0, got -3``.
    """

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 key: str | None = None):
        self.file, self.line, self.key, self.detail = file, line, key, message
        super().__init__(self.format())

    def format(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where += f":{self.line}"
        text = f"{where}: {self.key}: {self.detail}" if self.key else f"{where}: {self.detail}"
        return text.translate(_ESCAPES)


class ProblemError(InputError):
    """A problem file is invalid."""


class DomainError(InputError):
    """A domain file is invalid."""


class CatalogError(InputError):
    """An object catalog entry or a mesh file is invalid."""


class RobotError(InputError):
    """A robot file is invalid."""


class PlanFileError(InputError):
    """A plan JSON file is invalid."""
