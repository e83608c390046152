"""CasADi Functions evaluated into numpy arrays in place."""
from __future__ import annotations

import casadi as ca


def bound(f: ca.Function, args, results):
    """``f.buffer()`` with its inputs and outputs bound to these numpy arrays: (buffer, run);
    each run reads the arguments' current values and writes the results in place (no DM
    conversions: half the time of a plain call in ENGINEERING.md's measurement). The buffer
    must be kept alive as long as run is called; a sparse output fills only its nonzeros, so
    outputs meant as dense arrays must be ``ca.densify``'d."""
    buf, run = f.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate(results):
        buf.set_res(i, memoryview(a))
    return buf, run
