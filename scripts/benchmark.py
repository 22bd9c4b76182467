#!/usr/bin/env python3
"""Benchmarks of kite_sim_ros, printed as tables. Timings are measured here, never asserted in tests.

    python scripts/benchmark.py [--repeat N] [SECTION ...]

Sections: particles (basin-hopping fit cold versus cached load); solvers (wall time per 20 ms
step of AP2 with 6 tether segments in thesis case 1 and in a manoeuvre, per solver); recording
(what writing every topic to an MCAP bag adds to a step).
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import math

import numpy as np

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.sim.particle_cache import load_particle_model
from kite_sim_ros.sim.simulator import Inputs, Simulator
from kite_sim_ros.sim.solvers import SOLVERS, SolverSettings


def bench_particles(repeat: int) -> None:
    print("Particle model: basin-hopping fit (cold) versus cache hit (warm)")
    print(f"{'kite':<8}{'cold s':>10}{'warm ms':>10}{'ratio':>10}   bar: cold < 10 s, warm < 0.5 s")
    for name in ("ap2", "sgs136"):
        kite = load_kite(name)
        cold, warm = [], []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                load_particle_model(kite, directory=Path(tmp))
                cold.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                _, cached = load_particle_model(kite, directory=Path(tmp))
                warm.append(time.perf_counter() - t0)
                assert cached
        c, w = statistics.median(cold), statistics.median(warm)
        print(f"{name:<8}{c:>10.3f}{1000 * w:>10.2f}{c / w:>10.0f}")


def _manoeuvre(t: float) -> Inputs:
    """Rolling reversals every second and a reel-out: a flight that keeps the solver busy."""
    return Inputs(aileron=math.radians(10.0) * (1 if int(t) % 2 == 0 else -1),
                  elevator=math.radians(-2.0), winch_speed=2.0)


def bench_solvers(repeat: int, seconds: float = 20.0, dt: float = 0.02) -> None:
    print(f"Solvers: AP2, 6 tether segments, v_ref 35 m/s (thesis case 1), {seconds:g} s at "
          f"{1 / dt:g} Hz, after a 1 s warm-up")
    print(f"{'solver':<11}{'flight':<11}{'mean ms':>9}{'p95 ms':>9}{'max ms':>9}{'res/step':>10}"
          f"{'RTF':>7}{'retries':>9}{'failed':>8}")
    for name in SOLVERS:
        for flight, command in (("case 1", lambda t: Inputs()), ("manoeuvre", _manoeuvre)):
            sim = Simulator("ap2", environment=Environment(v_ref=35.0),
                            solver=SolverSettings(name=name))
            for _ in range(int(1.0 / dt)):
                sim.step(dt, command(sim.time))
            walls, evaluations, retries, failed = [], [], 0, 0
            for _ in range(int(seconds / dt)):
                o = sim.step(dt, command(sim.time))
                walls.append(o.solver.wall_time)
                evaluations.append(o.solver.residual_evaluations)
                retries += o.solver.retries
                failed += o.solver.failed
            walls = np.array(walls) * 1000.0
            rtf = dt * 1000.0 / walls.mean()
            print(f"{name:<11}{flight:<11}{walls.mean():>9.2f}{np.percentile(walls, 95):>9.2f}"
                  f"{walls.max():>9.2f}{np.mean(evaluations):>10.0f}{rtf:>7.1f}{retries:>9d}"
                  f"{failed:>8d}")
    print("(RTF: real-time factor, simulated time / wall time of the solver call)")


def bench_recording(repeat: int, steps: int = 500, dt: float = 0.02) -> None:
    from kite_sim_ros.io.messages import TOPIC_TYPES, observation_messages
    from kite_sim_ros.io.recorder import BagRecorder
    sim = Simulator("ap2", environment=Environment(v_ref=35.0), solver=SolverSettings(name="radau5ode"))
    observations = [sim.step(dt) for _ in range(steps)]
    with tempfile.TemporaryDirectory() as tmp:
        recorder = BagRecorder(Path(tmp) / "bench")
        convert, record = [], []
        for o in observations:
            t0 = time.perf_counter()
            observation_messages(o)
            t1 = time.perf_counter()
            recorder.write_observation(o)
            record.append(time.perf_counter() - t1)
            convert.append(t1 - t0)
        recorder.close()
        size = (Path(tmp) / "bench" / "bench_0.mcap").stat().st_size
    record = np.array(record) * 1000
    print(f"Recording all {len(TOPIC_TYPES)} topics of a step into MCAP (zstd), {steps} steps")
    print(f"{'':<28}{'mean ms':>9}{'p95 ms':>9}{'max ms':>9}   bar: < 1 ms per 50 Hz step")
    print(f"{'convert Observation':<28}{1000 * np.mean(convert):>9.3f}{1000 * np.percentile(convert, 95):>9.3f}"
          f"{1000 * np.max(convert):>9.3f}")
    print(f"{'convert + encode + write':<28}{record.mean():>9.3f}{np.percentile(record, 95):>9.3f}"
          f"{record.max():>9.3f}   (max includes the 1 s chunk flushes)")
    print(f"bag size: {size / steps / 1000:.1f} kB per step")


SECTIONS = {"particles": bench_particles, "solvers": bench_solvers, "recording": bench_recording}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("sections", nargs="*", help=f"any of {', '.join(SECTIONS)} (default all)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    unknown = set(args.sections) - set(SECTIONS)
    if unknown:
        parser.error(f"unknown section {', '.join(sorted(unknown))}")
    for name in args.sections or SECTIONS:
        SECTIONS[name](args.repeat)
        print()


if __name__ == "__main__":
    main()
