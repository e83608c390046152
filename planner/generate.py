"""Random lever problems for scaling benchmarks, generated from a seed.

Candidates are drawn from small menus (a few plank lengths, a few block kinds) so that, as in
found-object scenes, many candidates share a class: search time should then grow polynomially
with the number of candidates, not exponentially.
"""
from __future__ import annotations

import numpy as np

PLANK_LENGTHS = (1.5, 2.0, 2.5, 3.0)
BLOCKS = ("cinder_block", "crate_small", "crate_medium", "triangular_prism")


def random_lever(n_objects: int, gen_seed: int) -> dict:
    """A lever problem (as YAML data) with ``n_objects`` movable candidates (>= 2): at least
    one plank and one block, the rest drawn at random."""
    if n_objects < 2:
        raise ValueError("a lever problem needs at least 2 candidate objects")
    rng = np.random.default_rng([gen_seed, n_objects])
    mass = float(np.round(rng.uniform(30, 150), 1))
    size = [float(np.round(rng.uniform(0.4, 0.7), 2)), float(np.round(rng.uniform(0.4, 0.7), 2)),
            float(np.round(rng.uniform(0.6, 1.0), 2))]
    objects = [{"name": "load", "shape": "box", "size": size, "mass": mass, "fixed": True,
                "pose": {"xyz": [2.0, 0.0, size[2] / 2]},
                "lift": [-size[0] / 2, 0.0, -size[2] / 2 + 0.05]}]
    kinds = ["plank", "block"] + list(rng.choice(["plank", "block"], size=n_objects - 2))
    for i, kind in enumerate(kinds):
        if kind == "plank":
            length = float(rng.choice(PLANK_LENGTHS))
            objects.append({"name": f"plank{i}", "from": "lumber_2x4",
                            "size": [length, 0.089, 0.038], "mass": round(5.0 * length, 3)})
        else:
            objects.append({"name": f"block{i}", "from": str(rng.choice(BLOCKS))})
    return {"smplan": 1, "name": f"random-lever-n{n_objects}-s{gen_seed}", "domain": "lever",
            "robot": "krang", "seed": 0, "objects": objects,
            "goal": {"overturn": "load", "max_hand_force": 300}}


GENERATORS = {"random_lever": random_lever}
