"""Every numeric tolerance smplan uses, in one place, with the reason for each.

The plan JSON carries a copy (``Tolerances.as_dict``) so that ``smplan check`` judges a design
by the same numbers the planner used.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Tolerances:
    # The seed's acceptance test (002, Algorithm 1 line 9): total squared violation E(x).
    feasible_E: float = 1e-4
    # Residuals are scaled before squaring so that E <= feasible_E means "every constraint met
    # to about a millimetre / a thousandth of the force limit": a geometric residual is divided
    # by length_scale_m and a force residual by force_scale (times the force limit).
    length_scale_m: float = 0.1
    force_scale: float = 0.1
    # DESIGN §2: contacts within 1 mm, no interpenetration beyond 1 mm (checked with FCL).
    contact_m: float = 1e-3
    penetration_m: float = 1e-3
    # The solver aims inside every inequality by this much, so that the independent re-check
    # (which allows no slack on inequalities beyond `check_slack`) is not decided by round-off.
    margin_m: float = 2e-4
    margin_force_rel: float = 1e-3
    margin_ratio: float = 1e-3
    # Slack the re-check allows on inequalities: floating-point noise only.
    check_slack: float = 1e-6
    # The re-check's recomputed forces must agree with the forces the plan states.
    force_agreement_rel: float = 1e-6
    # A face, edge or axis counts as horizontal/parallel within this angle (rad).
    angle_rad: float = 1e-3
    # Smoothing inside norms, |v| = sqrt(v.v + eps^2), so derivatives exist at v = 0.
    norm_eps: float = 1e-9

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


TOL = Tolerances()
