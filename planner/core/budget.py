"""A wall-clock budget that work deep below its caller can look at.

The search hands its deadline down explicitly where it can (``solve_node``, the
certificates). A few steps run where no argument reaches: a robot's hand-height tables are
built inside the first robot node's constraint build (``Template.build``), 0.3-0.4 s of
SLSQP runs that a ``--timeout`` overran. They call ``check()`` between runs; the search
opens the scope (``until``) around its work and ends with "timeout" when ``Timeout``
reaches it. A context variable, not a global: a scope is its thread's (a bench worker's
solve and another's do not share one).
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from contextvars import ContextVar

_DEADLINE: ContextVar[float | None] = ContextVar("smplan_deadline", default=None)


class Timeout(Exception):
    """The budget's deadline passed."""


@contextmanager
def until(deadline: float | None):
    """``check()`` inside raises ``Timeout`` once ``deadline`` (``time.monotonic``) passes;
    None: no budget. Scopes nest; the inner one holds until it ends."""
    token = _DEADLINE.set(deadline)
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def check() -> None:
    deadline = _DEADLINE.get()
    if deadline is not None and time.monotonic() > deadline:
        raise Timeout
