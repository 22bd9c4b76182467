"""Many kites stepped at once: `BatchSimulator` over N Simulators (any kite definitions, winds,
initial states and commands; the radau_iia solver). Each control step the kites' solver calls
run in compiled code without the GIL, a contiguous share of the kites per thread, and the same
call fills each kite's row of `state` (sim/observation.py's VALUES, STATE first) from its new
solver state; a full `Observation` is built only when asked for (`observations()`, or
`observe=True`).

Every kite is the Simulator it was built as: its command goes through Simulator.begin_step
(bounds, actuators, winch set point) and its step ends in Simulator.end_step (clock, failure
count, ground contact and crash); a kite whose compiled attempt fails is recovered alone by its
own stepper (Stepper.recover: retries from its last good state). A kite therefore flies in a
batch exactly as it flies alone: the same compiled code on the same numbers (tested to the bit).
"""
from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Sequence

import numpy as np
from numba import njit, typed

from ..control.commands import Inputs
from ..model.kernel import kernel
from . import radau_iia as radau
from .initial_state import InitialState
from .observation import COLUMN, FORCE_GROUND, STATE, VALUES, Observation, kite_values
from .second_order import fill_model_state
from .simulator import Simulator
from .solvers import StepStatistics

__all__ = ["STATE", "VALUES", "BatchSimulator", "KitesView"]

# The fewest kites a thread must have for a second one to pay. Each step the threads' compiled
# calls run in parallel, but every kite's Python around them (its command, the retries, the end
# of its step: ~11 µs of its ~40) holds the GIL, and a thread pool's hand-off costs its own.
# Measured on the 2-core machine of this project, case 1, two threads' kite-steps per second
# over one thread's in the same process (scripts/benchmark.py's _batch_rates, two rounds):
# 8 kites 0.60-0.69, 16 kites 0.71-0.80, 32 kites 0.93-0.97, 64 kites 0.93-1.24.
KITES_PER_THREAD = 32


def default_threads(kites: int) -> int:
    """One thread per core, as long as each has KITES_PER_THREAD kites."""
    return max(1, min(os.cpu_count() or 1, kites // KITES_PER_THREAD))


@kernel
def observe_kite(problem, memory, row, attitude):
    """The VALUES of a kite from its solver state (memory.y) into row: the Observation's own
    (kite_values); attitude (3, 3) is scratch."""
    y, n2 = problem.y, memory.y.shape[0] // 2
    fill_model_state(memory.y[:n2], memory.y[n2:], y)
    kite_values(y, problem.inputs, problem.m, problem.w, row, attitude)


@njit(cache=True)
def observe_listed(problems, memories, k, row, attitude):
    """observe_kite of kite k of the typed lists (from Python: an item taken out of a typed list
    there would be converted to Python objects, a millisecond)."""
    observe_kite(problems[k], memories[k], row, attitude)


@njit(cache=True, nogil=True)
def step_kites(problems, memories, active, t_end, status, rows, attitudes, first, stop):
    """radau_iia.advance of every active kite k of first..stop-1 to t_end[k], its VALUES row
    where it succeeded; problems and memories are typed lists of one problem type. Without the
    GIL, so that threads step their shares of a batch at once."""
    for k in range(first, stop):
        if active[k]:
            status[k] = radau.advance(problems[k], memories[k], t_end[k])
            if status[k] == radau.STATUS_OK:
                observe_kite(problems[k], memories[k], rows[k], attitudes[k])


class BatchSimulator:
    """N Simulators stepped together (see the module's docstring). `threads`: how many share
    the kites (default: default_threads(N); at most one per kite)."""

    def __init__(self, simulators: Sequence[Simulator], *, threads: int | None = None):
        # (the first batch of a process compiles numba's typed lists, about 3 s: they are not
        # cached on disk)
        self.simulators = list(simulators)
        if not self.simulators:
            raise ValueError("a batch needs at least one Simulator")
        for k, sim in enumerate(self.simulators):
            if sim.solver_settings.name != "radau_iia":
                raise ValueError(f"kite {k}: the batch steps the radau_iia solver only "
                                 f"(got {sim.solver_settings.name})")
        n = len(self.simulators)
        self.threads = max(1, min(threads or default_threads(n), n))
        bounds = np.linspace(0, n, self.threads + 1).round().astype(int)
        self._shares = list(zip(bounds[:-1], bounds[1:]))
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None
        self._status = np.zeros(n, np.int64)
        self._active = np.zeros(n, np.bool_)
        self._t_end = np.zeros(n)
        self.state = np.zeros((n, len(VALUES)))      # the kites' VALUES rows after each step
        self._attitudes = np.zeros((n, 3, 3))         # the observation's scratch, per kite
        self._problems, self._memories = typed.List(), typed.List()
        self._held: list = []                      # the Python objects the typed lists hold
        for k, sim in enumerate(self.simulators):
            self._problems.append(sim.problem)
            self._memories.append(sim.stepper.memory)
            self._held.append((sim.problem, sim.stepper.memory))
            self._observe(k)

    def __len__(self) -> int:
        return len(self.simulators)

    def close(self) -> None:
        """Stop the threads (the batch steps on in this thread if used again)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def reset(self) -> np.ndarray:
        """Every kite back to its initial state; returns `state`."""
        for k in range(len(self.simulators)):
            self.reset_kite(k)
        return self.state

    def reset_kite(self, k: int, initial: InitialState | None = None) -> None:
        """Kite k back to its initial state (or to a new one, as Simulator.reset)."""
        self.simulators[k].reset(initial)
        self._observe(k)

    def _observe(self, k: int) -> None:
        self._refresh(k)
        observe_listed(self._problems, self._memories, k, self.state[k], self._attitudes[k])

    def _refresh(self, k: int) -> None:
        """The typed lists' entries of kite k, after its stepper restarted (a new memory) or its
        model changed (a new problem)."""
        sim = self.simulators[k]
        problem, memory = self._held[k]
        if sim.problem is not problem or sim.stepper.memory is not memory:
            self._problems[k], self._memories[k] = sim.problem, sim.stepper.memory
            self._held[k] = (sim.problem, sim.stepper.memory)

    def step(self, dt: float, inputs: Sequence[Inputs] | None = None, *,
             only: Sequence[bool] | None = None, observe: bool = False) -> np.ndarray:
        """Every kite by dt, kite k with inputs[k] (None: Inputs() for all); with `only` (N
        bools) just those kites, the others left as they are; a crashed or failed kite stays
        frozen, as alone. Returns `state` (N, len(VALUES)); with `observe` each Simulator's
        Observation is built at once, else on first access."""
        sims = self.simulators
        if inputs is None:
            inputs = [Inputs()] * len(sims)
        if len(inputs) != len(sims):
            raise ValueError(f"{len(inputs)} commands for {len(sims)} kites")
        if only is not None and len(only) != len(sims):
            raise ValueError(f"`only` names {len(only)} kites of {len(sims)}")
        began = time.perf_counter()
        clamped = [sim.begin_step(dt, command) if only is None or only[k] else None
                   for k, (sim, command) in enumerate(zip(sims, inputs))]
        for k, sim in enumerate(sims):
            self._active[k] = clamped[k] is not None
            self._t_end[k] = sim.time + dt
            self._refresh(k)
        args = (self._problems, self._memories, self._active, self._t_end, self._status,
                self.state, self._attitudes)
        if self._pool is None:
            step_kites(*args, 0, len(sims))
        else:
            list(self._pool.map(lambda share: step_kites(*args, *share), self._shares))
        for k, sim in enumerate(sims):
            if not self._active[k]:
                continue
            stats = StepStatistics()
            ok, message = sim.stepper.attempted(int(self._status[k]), self._t_end[k], stats)
            if not ok:                      # its retries, alone, from its last good state
                stats = sim.stepper.recover(self._t_end[k], stats, ok, message, began)
                self._observe(k)
            stats.wall_time = time.perf_counter() - began      # the batch step's, for each kite
            sim.end_step(stats, clamped[k], ground_force=float(self.state[k, FORCE_GROUND]),
                         observe=observe)
        return self.state

    def observations(self) -> list[Observation]:
        """Each kite's Observation of its present state."""
        return [sim.observation for sim in self.simulators]

    @property
    def frozen(self) -> np.ndarray:
        """(N,) bool: which kites crashed or were failed by the solver."""
        return np.array([sim.frozen for sim in self.simulators])

    def view(self) -> "KitesView":
        """The kites' present state as columns (a copy): `view().airspeed` is (N,)."""
        return KitesView(self.state.copy(), np.array([s.time for s in self.simulators]),
                         np.array([s.crashed for s in self.simulators]),
                         np.array([s.failed for s in self.simulators]))


class KitesView:
    """The VALUES columns of N kites as attributes ((N,) arrays), with their `time`, `crashed`
    and `failed`: what a reward of many kites reads (gym/vector_env.py), by the names of the
    Observation's fields."""

    def __init__(self, state: np.ndarray, times: np.ndarray, crashed: np.ndarray,
                 failed: np.ndarray):
        self.state, self.time, self.crashed, self.failed = state, times, crashed, failed

    def __getattr__(self, name: str) -> np.ndarray:
        if name in COLUMN:
            return self.state[:, COLUMN[name]]
        raise AttributeError(name)
