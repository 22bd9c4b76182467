"""One run of a sweep: its scenario, loaded and checked where the sweep starts (a worker gets the
checked settings, not files it may not have), flown headless and unrecorded by a worker, and
reduced to one row of scalars with the same names and values as kite_run --json's summary.
Whatever goes wrong is the row's `status` and `error`, never an exception: a sweep goes on past
a run that fails."""
from __future__ import annotations

import math

from ..io.schema import merged
from .grid import overrides

# the summary's keys a row leaves out: lists, and what only a live or recorded flight has
NOT_IN_ROWS = ("pumping_cycles", "stopped_by_signal", "bag")


def _plain(value):
    """A summary value as a table cell: NaN and infinities as empty (None), numpy scalars as
    Python's."""
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def summary_row(summary: dict) -> dict:
    """The scalars of a run's summary (the runner's and analysis/cycles.power_curve_statistics),
    as a results row carries them; `error` is the solver's message when it failed the flight."""
    row = {key: _plain(value) for key, value in summary.items() if key not in NOT_IN_ROWS}
    return {**row, "error": summary["solver_message"]}


def failed_row(error: BaseException | str) -> dict:
    """The row of a run that raised (or whose worker died): status failed and what happened."""
    if isinstance(error, BaseException):
        text = str(error).strip().splitlines()
        error = f"{type(error).__name__}: {text[0]}" if text else type(error).__name__
    return {"status": "failed", "error": str(error)}


def load_run(scenario: str, sets: dict, point: dict):
    """The checked Scenario of one run: the sweep's --set, then the run's axis values (raises
    the ConfigError of a value the scenario refuses)."""
    from ..sim.scenario import load_scenario
    return load_scenario(scenario, merged(sets, overrides(point)))


def fly(scenario, duration: float | None = None) -> dict:
    """The row of one run (a Scenario, as load_run made it): `status` ok / crashed / failed and
    the summary's scalars; a run that raises is a failed row saying what it raised."""
    from ..sim.runner import run_scenario        # imported on the worker, where it flies
    try:
        return summary_row(run_scenario(scenario, out=None, duration=duration))
    except Exception as e:
        return failed_row(e)


def fly_batch(scenarios, duration: float | None = None) -> list[dict]:
    """The rows of several runs flown together through one batch (sim/batch_runner.py): each
    row as fly() gives it, but the wall times; if the batch raises, each of its runs is a failed
    row. A run of another solver than radau_iia (the batch steps that one only) flies alone."""
    from ..sim.batch_runner import run_scenarios
    batched = [k for k, s in enumerate(scenarios) if s.solver.name == "radau_iia"]
    rows = {k: fly(s, duration) for k, s in enumerate(scenarios) if k not in batched}
    try:
        summaries = run_scenarios([scenarios[k] for k in batched], duration)
        rows.update({k: summary_row(s) for k, s in zip(batched, summaries)})
    except Exception as e:
        rows.update({k: failed_row(e) for k in batched})
    return [rows[k] for k in range(len(scenarios))]
