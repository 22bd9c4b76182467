"""Run a scenario headless (no DDS, as fast as it can), record it, and summarise the flight."""
from __future__ import annotations

import dataclasses
import math
import os
import time
from pathlib import Path

from .. import compile_cache
from ..analysis.cycles import (cycle_statistics, flight_status, in_envelope,
                               power_curve_statistics)
from ..control.autopilot import Autopilot, AutopilotOutput
from ..control.commands import Inputs
from ..control.kite_state import KiteState
from ..control.schedule import ControlRow, ControlSchedule
from ..io.messages import AUTOPILOT_TOPICS, autopilot_messages, force_limits
from ..io.recorder import BagRecorder, info_data
from .scenario import Scenario, flight_info
from .simulator import Simulator


def build(scenario: Scenario) -> tuple[Simulator, ControlSchedule]:
    """The simulator of a scenario and its command schedule (a trimmed glide starts steady and
    holds the trim elevator unless the rows say otherwise)."""
    sim = Simulator(scenario.kite, environment=scenario.environment, tether=scenario.tether,
                    initial=scenario.initial, solver=scenario.solver, winch=scenario.winch,
                    ground=scenario.ground)
    defaults = ControlRow(0.0, aileron_deg=0.0, elevator_deg=0.0, rudder_deg=0.0, winch_speed=0.0)
    if sim.trim_elevator is not None:
        defaults = dataclasses.replace(defaults, elevator_deg=math.degrees(sim.trim_elevator))
    return sim, ControlSchedule(scenario.controls, defaults)


class Running:
    """Mean, minimum and maximum of a series, without keeping it."""

    def __init__(self):
        self.n, self.total, self.low, self.high = 0, 0.0, math.inf, -math.inf

    def add(self, value: float) -> None:
        self.n += 1
        self.total += value
        self.low, self.high = min(self.low, value), max(self.high, value)

    @property
    def mean(self) -> float:
        return self.total / self.n if self.n else math.nan


# what the cycle statistics read of each step
_CYCLE_SERIES = ("times", "phases", "powers", "forces", "lengths", "reel_speeds", "speeds",
                 "winch_modes", "f_lows", "f_highs", "alphas", "heights", "quasi_steady_forces",
                 "elevations", "azimuths", "wind_speeds")


def _sample(o, command: AutopilotOutput | None) -> tuple:
    """One step's values of _CYCLE_SERIES; without a command (the initial state) no phase,
    mode or limits, as a bag has none before the autopilot's first message."""
    phase, mode, (f_low, f_high) = (("", "", (math.nan, math.nan)) if command is None else
                                    (command.phase, command.winch_mode, force_limits(command)))
    return (o.time, phase, o.power, o.tether_force_ground, o.tether_length, o.reel_out_speed,
            o.airspeed, mode, f_low, f_high, o.angle_of_attack, o.height, o.quasi_steady_force,
            o.elevation, o.azimuth, math.hypot(o.wind[0], o.wind[1]))


class FlightStatistics:
    """A flight's statistics for the summary, streamed: running aggregates, and the samples of
    the cycle under way only (a completed pumping cycle is summarised at the next one's start),
    so that memory stays flat however long the flight."""

    def __init__(self, first):
        self.start_length = first.tether_length
        self.series = {name: Running()
                       for name in ("power", "airspeed", "alpha", "beta", "force", "height")}
        # the initial state, no phase yet: the first step's sample has a step before it
        self.window = {name: [value] for name, value in zip(_CYCLE_SERIES, _sample(first, None))}
        self.completed: list[dict] = []
        self.failures = self.retries = 0
        self.last = first

    def add(self, o, command: AutopilotOutput | None = None) -> None:
        """One step's observation and the autopilot command that led to it (None: no autopilot)."""
        for name, value in (("power", o.power), ("airspeed", o.airspeed),
                            ("alpha", o.angle_of_attack), ("beta", o.sideslip),
                            ("force", o.tether_force_ground), ("height", o.height)):
            self.series[name].add(value)
        self.failures += o.solver.failed
        self.retries += o.solver.retries
        self.last = o
        if command is not None:
            self._add_to_cycle(o, command)

    def _add_to_cycle(self, o, command: AutopilotOutput) -> None:
        """The window holds the samples from the one before the last POWER start on (the
        rectangle rule gives each sample the step before it, as over the whole flight)."""
        sample = _sample(o, command)
        window = self.window
        cycling = "power" in window["phases"]
        starts = command.phase == "power" and (not cycling or window["phases"][-1] != "power")
        for name, value in zip(_CYCLE_SERIES, sample):
            window[name].append(value)
        if starts and cycling:           # a cycle ends: from the last POWER start to this sample
            self.completed += cycle_statistics(*(window[name] for name in _CYCLE_SERIES))
        if starts or not cycling:        # keep the sample before this one (and this one)
            for name in _CYCLE_SERIES:
                window[name] = window[name][-2:] if starts else window[name][-1:]

    def cycles(self) -> list[dict]:
        return list(self.completed)

    def summary(self, wall_time: float, cut_out: str = "") -> dict:
        """`cut_out`: why the autopilot gave the cycle up, where it ended the flight."""
        o, s = self.last, self.series
        deg = math.degrees
        return {
            "sim_time": o.time, "wall_time": wall_time,
            "real_time_factor": o.time / wall_time if wall_time > 0 else math.inf,
            "mean_power": s["power"].mean, "peak_power": s["power"].high,
            "tether_reeled_out": o.tether_length - self.start_length,
            "airspeed_min": s["airspeed"].low, "airspeed_max": s["airspeed"].high,
            "alpha_min_deg": deg(s["alpha"].low), "alpha_max_deg": deg(s["alpha"].high),
            "beta_min_deg": deg(s["beta"].low), "beta_max_deg": deg(s["beta"].high),
            "status": flight_status(o.crashed, o.failed, bool(cut_out)), "cut_out": cut_out,
            "crashed": o.crashed, "crash_particle": o.crash_particle,
            "solver_failed": o.failed, "solver_message": o.solver.message if o.failed else "",
            "solver_failures": int(self.failures), "solver_retries": int(self.retries),
            "force_min": s["force"].low, "force_max": s["force"].high,
        }


def run_scenario(scenario: Scenario, out: Path | None = None, duration: float | None = None,
                 progress=None, stop=None, announce=None, name: str = "") -> dict:
    """Fly the scenario; record it into the bag folder `out` (None: no bag); return the summary.
    `progress(t)` is called after every step; `stop()`, if given, is asked after every step and
    ends the flight when it returns a signal number (kite_run's SIGINT/SIGTERM); `announce(text)`
    is told before a long compile. The flight ends early, too, when the kite crashes, the
    solver fails it or the autopilot gives the cycle up outside its wind (`cut_out`, the
    reason: control/cut_out.py; the summary says which, in `status`). The wall time and
    real-time factor are the flight's: the model's compile (or load) before it is
    `startup_time`. `name`: the scenario's, for the bag's record of what flew. The summary's
    power-curve statistics (`cycles`, `mean_cycle_power`, `wind_at_height`, `band_fraction`,
    ...: analysis/cycles.py) are over the complete pumping cycles; `pumping_cycles` lists them
    when the autopilot flew."""
    if announce is not None and not compile_cache.compiled_before():
        announce(compile_cache.COMPILING.format(folder=os.environ.get("NUMBA_CACHE_DIR", "")))
    began = time.perf_counter()
    sim, schedule = build(scenario)
    sim.warm_up(1.0 / scenario.rate_hz)
    startup = time.perf_counter() - began
    autopilot = scenario_autopilot(scenario, sim)
    dt = 1.0 / scenario.rate_hz
    steps = flight_steps(scenario, duration)
    recorder = None
    if out is not None and scenario.record != "none":
        topics = None if scenario.record == "all" else scenario.record
        recorder = BagRecorder(out, topics=topics,
                               custom_data=info_data(**flight_info(scenario, name)))
        recorder.write_observation(sim.observation)
    stats = FlightStatistics(sim.observation)
    start, stopped, cut_out = time.perf_counter(), 0, ""
    try:
        for _ in range(steps):
            inputs, command = next_command(sim, schedule, autopilot, dt)
            if command is not None and command.cut_out:   # the landing is not modelled
                cut_out = command.cut_out
                break
            o = sim.step(dt, inputs)
            stats.add(o, command)
            if recorder is not None:
                recorder.write_observation(o)
                if command is not None:
                    for topic, message in autopilot_messages(command).items():
                        recorder.write(topic, AUTOPILOT_TOPICS[topic], message, o.time)
            if progress is not None:
                progress(o.time)
            stopped = stop() if stop is not None else 0
            if sim.frozen or stopped:
                break
    finally:
        if recorder is not None:
            recorder.close()
    return flight_summary(scenario, stats, autopilot, wall_time=time.perf_counter() - start,
                          startup=startup, cut_out=cut_out, stopped=stopped)


def scenario_autopilot(scenario: Scenario, sim: Simulator) -> Autopilot | None:
    """The scenario's autopilot for the kite its simulator flies (None: it flies a schedule)."""
    return Autopilot(scenario.autopilot, kite=sim.kite) if scenario.autopilot is not None else None


def flight_steps(scenario: Scenario, duration: float | None = None) -> int:
    """How many control steps a flight of `duration` s (default the scenario's) takes."""
    return int(round((duration or scenario.duration) / (1.0 / scenario.rate_hz)))


def next_command(sim: Simulator, schedule: ControlSchedule, autopilot: Autopilot | None,
                 dt: float) -> tuple[Inputs, AutopilotOutput | None]:
    """A flight's command for its next step: its autopilot's (committed), or its schedule's."""
    if autopilot is None:
        return schedule.inputs_at(sim.time), None
    command = autopilot.step(KiteState.from_observation(sim.observation), dt)
    return command.inputs, command


def flight_summary(scenario: Scenario, stats: FlightStatistics, autopilot: Autopilot | None, *,
                   wall_time: float, startup: float, cut_out: str = "", stopped: int = 0) -> dict:
    """The summary of a flown scenario (run_scenario's, and each of run_scenarios')."""
    summary = stats.summary(wall_time, cut_out)
    summary["startup_time"] = startup
    cycles = stats.cycles()
    summary.update(power_curve_statistics(cycles, scenario.environment.wind_speed,
                                          stats.series["height"].mean))
    summary["in_envelope"] = in_envelope(summary)
    if autopilot is not None:
        summary["pumping_cycles"] = cycles
        summary["figures_of_eight"] = autopilot.figures
    summary["stopped_by_signal"] = int(stopped)
    return summary
