"""radau_iia as a Stepper: the persistent numba Radau IIA (sim/radau_iia.py) on the kite's
second-order form, one compiled call per control step. Between calls it keeps the solver's step
size, Jacobian, factorisations and collocation polynomial; a restart (a retry, a reset) forgets
them."""
from __future__ import annotations

import numpy as np

from . import radau_iia as radau
from .compiled import CompiledCall
from .second_order import to_model_layout, to_solver_layout
from .solvers import SolverSettings, StepStatistics, Stepper


def solver_tolerances(n_positions: int, settings: SolverSettings) -> tuple[float, np.ndarray]:
    """rtol, and atol in the solver layout (positions and l_t, then velocities and v_ro)."""
    rtol, atol_position, atol_velocity = settings.tolerances()
    n2 = n_positions + 1
    atol = np.full(2 * n2, atol_velocity)
    atol[:n2] = atol_position
    return rtol, atol


class RadauStepper(Stepper):
    def __init__(self, problem, t0, y0, settings):
        self.rtol, self.atol = solver_tolerances(3 * problem.w.masses.shape[0], settings)
        self._advance = CompiledCall(radau.advance)
        super().__init__(problem, t0, y0, settings)

    @property
    def problem(self):
        return self._problem

    @problem.setter
    def problem(self, problem) -> None:
        # another problem (Simulator._new_model): the compiled entry (sim/compiled.py) is
        # looked up again at the next step
        self._problem = problem
        self._advance.reset()

    def _start(self, t0, y0, inith):
        s = self.settings
        self.memory = radau.make_memory(to_solver_layout(np.asarray(y0, float)), self.atol, self.rtol,
                                        inith, s.thet, s.fac1, s.fac2, s.quot1, s.quot2, s.min_step,
                                        s.maxsteps)
        self.memory.s[radau.S_T] = t0
        self.t, self.y = t0, np.array(y0, dtype=float)

    def _add_counters(self, stats: StepStatistics) -> None:
        c = self.memory.count.tolist()
        stats.steps += c[radau.C_STEPS]
        stats.residual_evaluations += c[radau.C_RHS]
        stats.jacobians += c[radau.C_JACOBIANS]
        stats.factorisations += c[radau.C_FACTORISATIONS]
        stats.error_test_failures += c[radau.C_REJECTED]

    def _attempt(self, t_end: float, stats: StepStatistics) -> tuple[bool, str]:
        """One compiled call to reach t_end: (ok, why not)."""
        status = self._advance(self.problem, self.memory, t_end)
        return self.attempted(status, t_end, stats)

    def attempted(self, status: int, t_end: float, stats: StepStatistics) -> tuple[bool, str]:
        """The outcome of a call that returned `status` (a STATUS_* code), counted into stats;
        on success the stepper stands at t_end."""
        self._add_counters(stats)
        ok = status == radau.STATUS_OK
        if ok:
            self.t, self.y = t_end, to_model_layout(self.memory.y)
        return ok, radau.STATUS_MESSAGES[status]
