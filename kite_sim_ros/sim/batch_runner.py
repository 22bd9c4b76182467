"""Several scenarios flown at once through one BatchSimulator (sim/batch.py): kite_sweep's
`--kites-per-task`. Each run is the flight run_scenario flies, to the bit: the same commands
(its autopilot or its schedule), the same steps, the same ends (a crash, a failed solver, a
cut-out), its own statistics. What differs is the summary's wall time and real-time factor,
which are the batch's (the kites fly together), and `startup_time`, the batch's build and
warm-up. No bags: a batch is for sweeps and studies, and run_scenario records."""
from __future__ import annotations

import time
from typing import Sequence

from ..control.commands import Inputs
from .batch import BatchSimulator
from .runner import (FlightStatistics, build, flight_steps, flight_summary, next_command,
                     scenario_autopilot)
from .scenario import Scenario


def run_scenarios(scenarios: Sequence[Scenario], duration: float | None = None, *,
                  threads: int = 1) -> list[dict]:
    """Fly every scenario (for `duration` s each, default its own) in one batch; their
    summaries, in order. They must share a control rate; `threads`: the batch's solver
    threads (1: this one, as a single-threaded sweep worker wants)."""
    if not scenarios:
        return []
    rates = {s.rate_hz for s in scenarios}
    if len(rates) > 1:
        raise ValueError(f"a batch flies one control rate (got {sorted(rates)} Hz)")
    dt = 1.0 / rates.pop()
    began = time.perf_counter()
    built = [build(s) for s in scenarios]
    sims = [sim for sim, _ in built]
    for sim in sims:
        sim.warm_up(dt)
    autopilots = [scenario_autopilot(s, sim) for s, sim in zip(scenarios, sims)]
    left = [flight_steps(s, duration) for s in scenarios]
    batch = BatchSimulator(sims, threads=threads)
    startup = time.perf_counter() - began
    stats = [FlightStatistics(sim.observation) for sim in sims]
    cut_out = [""] * len(sims)
    start = time.perf_counter()
    try:
        while True:
            flying = [left[k] > 0 and not cut_out[k] and not sim.frozen
                      for k, sim in enumerate(sims)]
            inputs, commands = [Inputs()] * len(sims), [None] * len(sims)
            for k, (sim, (_, schedule)) in enumerate(zip(sims, built)):
                if flying[k]:
                    inputs[k], commands[k] = next_command(sim, schedule, autopilots[k], dt)
                    if commands[k] is not None and commands[k].cut_out:
                        cut_out[k], flying[k] = commands[k].cut_out, False
            if not any(flying):
                break
            batch.step(dt, inputs, only=flying, observe=True)
            for k, sim in enumerate(sims):
                if flying[k]:
                    stats[k].add(sim.observation, commands[k])
                    left[k] -= 1
    finally:
        batch.close()
    wall = time.perf_counter() - start
    return [flight_summary(s, stats[k], autopilots[k], wall_time=wall, startup=startup,
                           cut_out=cut_out[k]) for k, s in enumerate(scenarios)]
