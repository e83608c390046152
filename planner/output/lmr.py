"""Lock-Move-Release load equalization for carrying a long object on two arms (seed 000
§3.2), as a state machine a robot or a simulator drives with force readings, and a simulated
two-support beam to drive it with.

EVALUATE waits until both arms' loads have changed by less than ``settle_change`` for
``settle_time_s`` (the seed's 0.1 units for 100 ms); if they then differ by ``trigger`` (1.0)
or more, LOCK grips the object on the less-loaded arm, MOVE OUTWARD moves the other arm out by
d = |d2 − d1| (seed 000 eq. 3) from the centre of mass that the loads imply (eq. 2), and
RELEASE lets go; then EVALUATE again. Loads are in newtons, positions in metres along the
object, left arm at the smaller coordinate.
"""
from __future__ import annotations

import enum
from collections import deque
from dataclasses import dataclass, field

import numpy as np


class State(enum.Enum):
    EVALUATE = "evaluate"
    LOCK = "lock"
    MOVE_OUTWARD = "move_outward"
    RELEASE = "release"
    STOPPED = "stopped"


@dataclass(frozen=True)
class LMRParams:
    settle_change: float = 0.1        # seed 000: change below 0.1 units ...
    settle_time_s: float = 0.1        # ... for 100 ms
    trigger: float = 1.0              # imbalance that starts an equalization
    max_iterations: int = 8           # lock-move-release cycles before giving up
    max_outward_m: float = 0.35       # how far an arm can still move out from where it holds

    def json(self) -> dict:
        return {"settle_change": self.settle_change, "settle_time_s": self.settle_time_s,
                "trigger": self.trigger, "max_iterations": self.max_iterations,
                "max_outward_m": self.max_outward_m}


@dataclass(frozen=True)
class Command:
    action: str                       # wait | hold | lock | move | release | stop
    arm: str | None = None            # left | right
    distance_m: float = 0.0
    reason: str = ""


def com_from_loads(x: float, y: float, s: float, p: float) -> float:
    """Seed 000 eq. 2: the centre of mass between supports s and p carrying loads x and y."""
    return (x * s + y * p) / (x + y)


def outward_distance(x: float, y: float, s: float, p: float) -> float:
    """Seed 000 eq. 3: how far the more-loaded arm moves out to equalize: d = |d2 − d1|."""
    c = com_from_loads(x, y, s, p)
    return abs(abs(p - c) - abs(s - c))


@dataclass
class LockMoveRelease:
    params: LMRParams = field(default_factory=LMRParams)
    state: State = State.EVALUATE
    iterations: int = 0
    travelled: dict = field(default_factory=lambda: {"left": 0.0, "right": 0.0})
    reason: str = ""
    _window: deque = field(default_factory=deque)
    _plan: tuple | None = None

    @property
    def equalized(self) -> bool:
        return self.state is State.EVALUATE and self._steady() and self._imbalance() < \
            self.params.trigger

    def _steady(self) -> bool:
        w = self._window
        if not w or w[-1][0] - w[0][0] < self.params.settle_time_s:
            return False
        L = [r[1] for r in w]
        R = [r[2] for r in w]
        return max(L) - min(L) < self.params.settle_change and \
            max(R) - min(R) < self.params.settle_change

    def _imbalance(self) -> float:
        return abs(self._window[-1][1] - self._window[-1][2])

    def update(self, t: float, load_left: float, load_right: float, at_left: float,
               at_right: float) -> Command:
        """Feed one reading (time, loads, contact positions); get what to do next."""
        P = self.params
        if self.state is State.STOPPED:
            return Command("stop", reason=self.reason)
        if self.state is State.EVALUATE:
            self._window.append((t, load_left, load_right))
            while self._window and t - self._window[0][0] > P.settle_time_s:
                if len(self._window) > 1 and t - self._window[1][0] >= P.settle_time_s:
                    self._window.popleft()
                else:
                    break
            if not self._steady():
                return Command("wait")
            if min(load_left, load_right) <= 0:
                return self._stop("the centre of mass is outside the arms: one arm carries "
                                  "nothing")
            if self._imbalance() < P.trigger:
                return Command("hold")
            if self.iterations >= P.max_iterations:
                return self._stop(f"not equalized after {self.iterations} lock-move-release "
                                  f"cycles (imbalance {self._imbalance():.2f} N)")
            heavy = "left" if load_left > load_right else "right"
            d = outward_distance(load_left, load_right, at_left, at_right)
            if self.travelled[heavy] + d > P.max_outward_m + 1e-9:
                return self._stop(f"cannot equalize: the {heavy} arm would have to move "
                                  f"{d:.3f} m further out, {P.max_outward_m - self.travelled[heavy]:.3f} m "
                                  "of travel is left")
            self._plan = (heavy, d)
            self.state = State.LOCK
            light = "right" if heavy == "left" else "left"
            return Command("lock", arm=light)
        if self.state is State.LOCK:
            self.state = State.MOVE_OUTWARD
            heavy, d = self._plan
            self.travelled[heavy] += d
            return Command("move", arm=heavy, distance_m=d)
        if self.state is State.MOVE_OUTWARD:
            self.state = State.RELEASE
            return Command("release")
        # RELEASE done: evaluate afresh.
        self.state = State.EVALUATE
        self.iterations += 1
        self._window.clear()
        return Command("wait")

    def _stop(self, reason: str) -> Command:
        self.state, self.reason = State.STOPPED, reason
        return Command("stop", reason=reason)


@dataclass
class TwoSupportBeam:
    """A rigid beam on two arms, for driving the controller: loads follow statics, read through
    a first-order sensor lag with noise; an arm moving outward slips on the beam by a random
    fraction (contact friction); point loads can be added at given times."""
    length_m: float
    mass_kg: float
    com_m: float                       # beam's own centre of mass, from its left end
    left_m: float                      # arm contact points, from the beam's left end
    right_m: float
    noise_N: float = 0.02
    lag_s: float = 0.03
    slip: float = 0.1                  # an outward move achieves (1 - U(0, slip)) of d
    g: float = 9.81
    added: list = field(default_factory=list)     # (time, kg, position from left end)
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    _read: np.ndarray | None = None

    def true_loads(self, t: float) -> tuple[float, float]:
        m, mc = self.mass_kg, self.mass_kg * self.com_m
        for ta, kg, x in self.added:
            if t >= ta:
                m, mc = m + kg, mc + kg * x
        c = mc / m
        s, p = self.left_m, self.right_m
        W = m * self.g
        return W * (p - c) / (p - s), W * (c - s) / (p - s)

    def read(self, t: float, dt: float) -> tuple[float, float]:
        true = np.array(self.true_loads(t))
        if self._read is None:
            self._read = true.copy()
        self._read += (true - self._read) * min(1.0, dt / self.lag_s)
        return tuple(self._read + self.rng.normal(0.0, self.noise_N, 2))

    def move_outward(self, arm: str, d: float) -> None:
        achieved = d * (1.0 - self.rng.uniform(0.0, self.slip))
        if arm == "left":
            self.left_m -= achieved
        else:
            self.right_m += achieved


def run(beam: TwoSupportBeam, ctrl: LockMoveRelease, t_end: float, dt: float = 0.01,
        lock_s: float = 2.0, release_s: float = 3.5) -> list[dict]:
    """Drive the controller with the beam until t_end; the lock and release take the seed's
    2 s and 3.5 s. Returns the log of commands that did something."""
    t, log, busy_until = 0.0, [], 0.0
    while t < t_end:
        L, R = beam.read(t, dt)
        if t >= busy_until:
            cmd = ctrl.update(t, L, R, beam.left_m, beam.right_m)
            if cmd.action == "move":
                beam.move_outward(cmd.arm, cmd.distance_m)
            if cmd.action in ("lock", "release"):
                busy_until = t + (lock_s if cmd.action == "lock" else release_s)
            if cmd.action not in ("wait", "hold"):
                log.append({"t": round(t, 3), **cmd.__dict__})
            if cmd.action == "stop":
                break
        t += dt
    return log
