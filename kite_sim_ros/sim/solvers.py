"""The solvers of a control step: Assimulo's Radau5DAE (the thesis' solver, on R(t, y, ẏ) = 0) and
Radau5ODE (the same Hairer method on ẏ = f(y)), and radau_iia, our persistent numba RADAU5 on the
second-order form (sim/radau_iia.py); each stepped once per control step with recovery from
failures."""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from assimulo.exception import AssimuloException
from assimulo.problem import Explicit_Problem, Implicit_Problem
from assimulo.solvers import Radau5DAE, Radau5ODE

log = logging.getLogger(__name__)
SOLVERS = ("radau_iia", "radau5dae", "radau5ode")
# (rtol, atol of positions and tether length, atol of velocities) when a setting leaves them out:
# Table 5.9 for Assimulo's Radau5. radau_iia's error estimate is that of RADAU5 on the
# second-order form, without Radau5DAE's control of the accelerations; at rtol 1e-7 and atol
# 0.1 mm / 1e-6 m/s it keeps a manoeuvring AP2 within 5 mm of an rtol 1e-8 reference over 60 s
# (at 1e-6 / 1.8 mm / 3e-5: 58 mm; Radau5DAE at Table 5.9: ~0.5 m) for about 4 % more time per
# step than those (scripts/benchmark.py solvers).
DEFAULT_TOLERANCES = {"radau_iia": (1e-7, 1e-4, 1e-6), "radau5dae": (1e-3, 1.8e-2, 3e-4),
                      "radau5ode": (1e-3, 1.8e-2, 3e-4)}


@dataclass(frozen=True)
class SolverSettings:
    """Thesis Table 5.9, except quot1 = 0.99: with 1.0 Radau5 aborts with 'step size became too
    small' at a step's end about once per 3000 steps. Tolerances left None are the solver's
    DEFAULT_TOLERANCES. min_step is radau_iia's step floor."""
    name: str = field(default="radau_iia", metadata={"choices": SOLVERS})
    inith: float = field(default=0.003, metadata={"gt": 0.0})
    thet: float = 0.09
    fac1: float = 0.15
    fac2: float = 10.0
    quot1: float = 0.99
    quot2: float = 1.5
    atol_position: float | None = field(default=None, metadata={"gt": 0.0})
    atol_velocity: float | None = field(default=None, metadata={"gt": 0.0})
    rtol: float | None = field(default=None, metadata={"gt": 0.0})
    max_retries: int = field(default=3, metadata={"ge": 0})
    maxsteps: int = field(default=20000, metadata={"gt": 0})
    min_step: float = field(default=1e-9, metadata={"gt": 0.0})

    def tolerances(self) -> tuple[float, float, float]:
        """(rtol, atol_position, atol_velocity), the solver's defaults where None."""
        given = (self.rtol, self.atol_position, self.atol_velocity)
        return tuple(g if g is not None else d for g, d in zip(given, DEFAULT_TOLERANCES[self.name]))


@dataclass
class StepStatistics:
    """What one control step cost the solver."""
    steps: int = 0
    residual_evaluations: int = 0
    jacobians: int = 0
    factorisations: int = 0
    error_test_failures: int = 0
    retries: int = 0
    failed: bool = False
    message: str = ""
    wall_time: float = 0.0


# Assimulo's Radau5 counts per simulate() call (it restarts there); the finite-difference
# Jacobian's evaluations are counted apart from the others.
_COUNTERS = (("steps", ("nsteps",)), ("residual_evaluations", ("nfcns", "nfcnjacs")),
             ("jacobians", ("njacs",)), ("error_test_failures", ("nerrfails",)),
             ("factorisations", ("nlus",)))


def advance_with_retries(stepper, t_end: float) -> StepStatistics:
    """Integrate to t_end; on failure retry from the last good state with inith / 10 each time;
    a failure that persists leaves the state at the last good one and is reported. `stepper`
    has settings, t, y, _attempt(t_end, stats) and _start(t, y, inith)."""
    stats = StepStatistics()
    start = time.perf_counter()
    inith = stepper.settings.inith
    while True:
        ok, message = stepper._attempt(t_end, stats)
        if ok:
            break
        if stats.retries >= stepper.settings.max_retries:
            stats.failed, stats.message = True, message
            log.warning("solver failed at t=%.3f after %d retries: %s", stepper.t, stats.retries,
                        message)
            stepper._start(stepper.t, stepper.y, stepper.settings.inith)
            break
        stats.retries += 1
        inith /= 10.0
        stepper._start(stepper.t, stepper.y, inith)
    stats.wall_time = time.perf_counter() - start
    return stats


class Stepper:
    """Integrates R(t, y, ẏ) = 0 (Radau5DAE) or ẏ = f(y) (Radau5ODE) from one control step to the
    next, keeping the last good (t, y) to retry from with a smaller initial step on failure.
    `rhs(y)` and `residual(y, yd)` return preallocated arrays the solver copies at once."""

    def __init__(self, rhs, residual, t0: float, y0: np.ndarray, settings: SolverSettings,
                 n_positions: int):
        self.rhs, self.residual, self.settings = rhs, residual, settings
        self.rtol, atol_position, atol_velocity = settings.tolerances()
        atol = np.full(y0.shape, atol_velocity)
        atol[:n_positions] = atol_position
        atol[-2] = atol_position               # tether length with the positions
        self.atol = atol
        self._start(t0, y0, settings.inith)

    def _start(self, t0, y0, inith):
        s = self.settings
        if s.name == "radau5dae":
            problem = Implicit_Problem(lambda t, y, yd: self.residual(y, yd), y0,
                                       self.rhs(y0).copy(), t0)
            solver = Radau5DAE(problem)
        else:
            problem = Explicit_Problem(lambda t, y: self.rhs(y), y0, t0)
            solver = Radau5ODE(problem)
        solver.verbosity = 50
        solver.inith, solver.thet, solver.fac1, solver.fac2 = inith, s.thet, s.fac1, s.fac2
        solver.quot1, solver.quot2 = s.quot1, s.quot2
        solver.atol, solver.rtol, solver.maxsteps = self.atol, self.rtol, s.maxsteps
        self.solver = solver
        self.t, self.y = t0, np.array(y0, dtype=float)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Start again from (t0, y0), e.g. after the inputs jumped or a reset."""
        self._start(t0, y0, self.settings.inith)

    def _add_counters(self, stats: StepStatistics) -> None:
        counted = self.solver.statistics
        for ours, theirs in _COUNTERS:
            setattr(stats, ours, getattr(stats, ours) + int(sum(counted[k] for k in theirs)))

    def _attempt(self, t_end: float, stats: StepStatistics) -> tuple[bool, str]:
        """One try to reach t_end from the current state: (ok, why not)."""
        try:
            self.solver.simulate(t_end, 1)
            ok = bool(np.all(np.isfinite(self.solver.y)))
            message = "" if ok else "non-finite state"
        except (AssimuloException, ArithmeticError, ValueError) as e:
            ok, message = False, str(e).strip().splitlines()[-1][:200]
        self._add_counters(stats)
        for history in (self.solver.t_sol, self.solver.y_sol, getattr(self.solver, "yd_sol", [])):
            history.clear()         # keep memory flat: nothing is read from the history
        if ok:
            self.t, self.y = float(self.solver.t), np.array(self.solver.y, dtype=float)
        return ok, message

    advance = advance_with_retries
