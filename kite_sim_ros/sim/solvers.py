"""The solvers of a control step, behind one interface: a Stepper integrates the kite from one
control step to the next and recovers from failures; `make_stepper` picks the implementation the
solver settings name:

- radau_iia: our persistent numba RADAU5 on the second-order form (sim/radau_iia.py,
  sim/radau_stepper.py), the default;
- radau5dae: Assimulo's Radau5DAE on R(t, y, ẏ) = 0, the thesis' solver (sim/assimulo_stepper.py);
- radau5ode: Assimulo's Radau5ODE, the same Hairer method on ẏ = f(y).

Each takes the model once, as the KiteProblem of sim/second_order.py (constants, the step's
inputs array, workspaces)."""
from __future__ import annotations

import logging
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..model.fields import Checked, setting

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
class SolverSettings(Checked):
    """Thesis Table 5.9, except quot1 = 0.99: with 1.0 Radau5 aborts with 'step size became too
    small' at a step's end about once per 3000 steps. Tolerances left none are the solver's
    DEFAULT_TOLERANCES."""
    name: str = setting("radau_iia", "the solver: radau_iia, radau5dae or radau5ode",
                        choices=SOLVERS)
    inith: float = setting(0.003, "initial step size, s", gt=0.0)
    thet: float = setting(0.09, "Newton rate above which a new Jacobian is computed", gt=0.0,
                          lt=1.0)
    fac1: float = setting(0.15, "smallest ratio of a new step size to the last", gt=0.0, le=1.0)
    fac2: float = setting(10.0, "largest ratio of a new step size to the last", ge=1.0)
    quot1: float = setting(0.99, "keep the step size (and its LU) if the proposal is within "
                           "quot1..quot2 of it", gt=0.0, le=1.0)
    quot2: float = setting(1.5, "see quot1", ge=1.0)
    atol_position: float | None = setting(None, "absolute tolerance of positions and the tether "
                                          "length, m (none: the solver's default)", gt=0.0)
    atol_velocity: float | None = setting(None, "absolute tolerance of velocities, m/s (none: "
                                          "the solver's default)", gt=0.0)
    rtol: float | None = setting(None, "relative tolerance (none: the solver's default)", gt=0.0,
                                 lt=1.0)
    max_retries: int = setting(2, "retries of a failed step, each from the last good state "
                               "with a tenth of the initial step", ge=0)
    # a 20 ms control step takes 1-10 steps when all is well; 500 steps (at ~0.1 ms each) bound
    # the time a failing attempt costs, and with the retries the time a step may take
    maxsteps: int = setting(500, "most solver steps in one attempt at a control step", gt=0)
    max_failed_steps: int = setting(10, "this many control steps failing in a row fail the "
                                    "flight (the state stays frozen until a reset)", ge=1)
    min_step: float = setting(1e-9, "radau_iia: a step below this fails, s", gt=0.0)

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


class Stepper(ABC):
    """Integrates a KiteProblem from one control step to the next, keeping the last good (t, y);
    a failed attempt is retried from there with inith / 10 each time, and a failure that
    persists is reported in the step's statistics with the state left at the last good one.
    Subclasses provide _start (a fresh solver at (t0, y0) with an initial step) and _attempt
    (one try to reach t_end)."""

    def __init__(self, problem, t0: float, y0: np.ndarray, settings: SolverSettings):
        self.problem, self.settings = problem, settings
        self._start(t0, y0, settings.inith)

    @abstractmethod
    def _start(self, t0: float, y0: np.ndarray, inith: float) -> None:
        """A fresh solver at (t0, y0); sets self.t, self.y."""

    @abstractmethod
    def _attempt(self, t_end: float, stats: StepStatistics) -> tuple[bool, str]:
        """One try to reach t_end from (self.t, self.y), counted into stats: (ok, why not)."""

    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Start again from (t0, y0), forgetting what the solver learned (step size, Jacobian)."""
        self._start(t0, y0, self.settings.inith)

    def advance(self, t_end: float) -> StepStatistics:
        """Integrate to t_end with the recovery described above."""
        stats = StepStatistics()
        start = time.perf_counter()
        ok, message = self._attempt(t_end, stats)
        return self.recover(t_end, stats, ok, message, start)

    def recover(self, t_end: float, stats: StepStatistics, ok: bool, message: str,
                start: float) -> StepStatistics:
        """After a first attempt at t_end (ok, or why not): the retries of advance, and the
        step's wall time since `start` (perf_counter). The batch stepper (sim/batch.py) makes
        every kite's first attempt in one compiled call and comes here with each."""
        inith = self.settings.inith
        while not ok:
            if stats.retries >= self.settings.max_retries:
                stats.failed, stats.message = True, message
                log.warning("solver failed at t=%.3f after %d retries: %s", self.t, stats.retries,
                            message)
                self._start(self.t, self.y, self.settings.inith)
                break
            stats.retries += 1
            inith /= 10.0
            self._start(self.t, self.y, inith)
            ok, message = self._attempt(t_end, stats)
        stats.wall_time = time.perf_counter() - start
        return stats


def make_stepper(problem, t0: float, y0: np.ndarray, settings: SolverSettings) -> Stepper:
    """The Stepper of settings.name (imported on demand: Assimulo only when it is chosen)."""
    if settings.name == "radau_iia":
        from .radau_stepper import RadauStepper
        return RadauStepper(problem, t0, y0, settings)
    from .assimulo_stepper import AssimuloStepper
    return AssimuloStepper(problem, t0, y0, settings)
