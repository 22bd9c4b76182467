#!/usr/bin/env python3
"""Benchmarks of kite_sim_ros, printed as tables. Timings are measured here, never asserted in tests.

    python scripts/benchmark.py [--repeat N] [SECTION ...]
    python scripts/benchmark.py batch --kites N --json

Sections: particles (basin-hopping fit cold versus cached load); solvers (per solver, the thesis
AP2 with 6 tether segments over 60 s of thesis case 1 and of a manoeuvre: wall time per 20 ms
step, work per step, deviation from an rtol 1e-8 reference; then radau_iia's cost for 6..48 segments);
recording (what writing every topic to an MCAP bag adds to a step); loop (what a user runs:
kite_run's flight of case 1 recording odom, the winch and the power, and of the pumping cycles
with the autopilot, beside the solver calls alone); batch (sim/batch.py: kite-steps per second
of N kites of case 1 stepped together, N = 1, 8, 64, beside one Simulator.step at a time; with
--kites N --json one line {"kites", "kite_steps_per_s", "single_kite_steps_per_s"}); node
(kite_sim at 50 Hz in realtime recording every topic, --node-seconds long: its compute per step
and its overruns, read off its own /diagnostics).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import math

import numpy as np

from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.model.tether import TetherParameters
from kite_sim_ros.sim.particle_cache import load_particle_model
from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.sim.simulator import Simulator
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


FLIGHTS = (("case 1", lambda t: Inputs()), ("manoeuvre", _manoeuvre))
# the thesis' AP2 flies thesis case 1 (scenario case1_rigidity) and the manoeuvre, as when issue
# 19's figures were measured; the calibrated AP2 rolls twice as hard per degree of aileron and
# the manoeuvre's reversals put it into the ground within 8.5 s
KITE = "ap2_thesis"
TIGHT = dict(rtol=1e-8, atol_position=1e-8, atol_velocity=1e-8)
# the flights start from rest: by 20 s the launch's transient is over (case 1 flies steadily;
# at 5-10 s a step still costs 40 % more than at 40-60 s)
STEADY_FROM = 20.0
WING_TIP = 2          # m2, the right wing's particle


def _fly(settings: SolverSettings, command, seconds: float, dt: float, segments: int = 6):
    """Fly from the start; per step the solver's and the whole step's wall time, the work, the
    kite cg and the wing-tip particle."""
    sim = Simulator(KITE, environment=Environment(v_ref=35.0), solver=settings,
                    tether=TetherParameters(segments=segments))
    rows = []
    for _ in range(int(round(seconds / dt))):
        t0 = time.perf_counter()
        o = sim.step(dt, command(sim.time))
        wall = time.perf_counter() - t0
        if sim.frozen:          # a frozen kite repeats its last step's statistics
            raise RuntimeError(f"{KITE} crashed or failed at {sim.time:.2f} s: nothing to time")
        s = o.solver
        rows.append((s.wall_time, wall, s.residual_evaluations, s.jacobians, s.factorisations,
                     s.steps, s.retries, s.failed, *o.cg_position, *o.kite_positions[WING_TIP]))
    return np.array(rows)


def _deviation(run, reference, columns):
    return 1000.0 * np.linalg.norm(run[:, columns] - reference[:, columns], axis=1).max()


def bench_solvers(repeat: int, seconds: float = 60.0, dt: float = 0.02) -> None:
    print(f"Solvers: {KITE}, 6 tether segments, v_ref 35 m/s (thesis case 1), {seconds:g} s at "
          f"{1 / dt:g} Hz from the start; every solver with its default tolerances")
    for name in SOLVERS:                      # compile and warm the caches outside the timing
        Simulator(KITE, solver=SolverSettings(name=name)).step(dt)
    references, cg, tip = {}, slice(8, 11), slice(11, 14)
    for flight, command in FLIGHTS:
        references[flight] = _fly(SolverSettings(name="radau_iia", **TIGHT), command, seconds, dt)
    check = {f: _fly(SolverSettings(name="radau5ode", **TIGHT), c, 10.0, dt) for f, c in FLIGHTS}
    print("reference: radau_iia at rtol = atol = 1e-8; against radau5ode at 1e-8 over 10 s it "
          "deviates " + ", ".join(f"{_deviation(check[f], references[f][:len(check[f])], cg):.4f} mm"
                                  f" ({f})" for f, _ in FLIGHTS))
    header = (f"{'solver':<11}{'flight':<11}{'mean ms':>8}{'p95 ms':>8}{'max ms':>8}{'RTF':>7}"
              f"{'x DAE':>7}{'res/st':>7}{'jac/st':>7}{'LU/st':>7}{'steps':>7}{'retry':>6}"
              f"{'fail':>5}{'cg mm':>9}{'tip mm':>9}{'RTF sim':>8}{'ms/sim s':>9}{f'RTF {STEADY_FROM:g}-{seconds:g}':>10}")
    print(header)
    dae_mean = {}
    for name in sorted(SOLVERS, key=lambda n: n != "radau5dae"):
        for flight, command in FLIGHTS:
            run = _fly(SolverSettings(name=name), command, seconds, dt)
            walls = run[:, 0] * 1000.0
            settled = walls[int(round(STEADY_FROM / dt)):]      # the launch's transient over
            if name == "radau5dae":
                dae_mean[flight] = walls.mean()
            reference = references[flight]
            print(f"{name:<11}{flight:<11}{walls.mean():>8.3f}{np.percentile(walls, 95):>8.3f}"
                  f"{walls.max():>8.2f}{dt * 1000.0 / walls.mean():>7.0f}"
                  f"{dae_mean[flight] / walls.mean():>7.1f}{run[:, 2].mean():>7.1f}"
                  f"{run[:, 3].mean():>7.2f}{run[:, 4].mean():>7.2f}{run[:, 5].mean():>7.2f}"
                  f"{int(run[:, 6].sum()):>6d}{int(run[:, 7].sum()):>5d}"
                  f"{_deviation(run, reference, cg):>9.2f}{_deviation(run, reference, tip):>9.2f}"
                  f"{dt / run[:, 1].mean():>8.0f}{walls.mean() / dt:>9.2f}"
                  f"{dt * 1000.0 / settled.mean():>10.0f}")
    print("(RTF: simulated time / wall time of the solver call; x DAE: speed-up against radau5dae "
          "in this run;\n res/st, jac/st, LU/st, steps: residual evaluations (radau5dae and "
          "radau5ode: with their finite-\n difference Jacobians'), Jacobians, LU factorisations and "
          "solver steps per 20 ms step; cg, tip: maximum\n deviation of the kite cg and of m2 from "
          "the reference; RTF sim: the same for the whole Simulator.step; ms/sim s: the solver's\n"
          f" wall time per simulated second, the peers' measure; RTF {STEADY_FROM:g}-{seconds:g}: "
          "the solver's RTF after the launch from rest)")
    bench_scaling(dt)


def bench_scaling(dt: float = 0.02, seconds: float = 10.0) -> None:
    print(f"\nradau_iia against tether segments: case 1, {seconds:g} s from the start")
    print(f"{'segments':>8}{'states':>8}{'mean ms':>9}{'RTF':>7}{'res/st':>8}{'jac/st':>8}"
          f"{'LU/st':>7}{'jac ms':>8}{'LU ms':>7}")
    costs = []
    for n in (6, 12, 24, 48):
        Simulator(KITE, tether=TetherParameters(segments=n)).step(dt)       # warm
        run = _fly(SolverSettings(name="radau_iia"), FLIGHTS[0][1], seconds, dt, segments=n)
        jac_ms, lu_ms = _jacobian_and_factorisation_ms(n)
        mean = run[:, 0].mean() * 1000.0
        costs.append(mean)
        print(f"{n:>8}{6 * (n - 1 + 6) + 2:>8}{mean:>9.3f}{dt * 1000.0 / mean:>7.0f}"
              f"{run[:, 2].mean():>8.1f}{run[:, 3].mean():>8.2f}{run[:, 4].mean():>7.2f}"
              f"{jac_ms:>8.3f}{lu_ms:>7.3f}")
    exponent = np.polyfit(np.log([6, 12, 24, 48]), np.log(costs), 1)[0]
    tail = np.polyfit(np.log([12, 24, 48]), np.log(costs[1:]), 1)[0]
    print(f"cost ~ segments^{exponent:.2f} (fit over 6..48; {tail:.2f} over 12..48)")


def _jacobian_and_factorisation_ms(segments: int, repeat: int = 50):
    """Wall time of one Jacobian and of one factorisation pair at a flying state."""
    from numba import njit

    from kite_sim_ros.sim import radau_iia as radau
    from kite_sim_ros.sim.profile_lu import find_profile
    from kite_sim_ros.sim.second_order import acceleration_jacobian

    @njit
    def jacobian(problem, x, v, jx, jv, profile):
        acceleration_jacobian(problem, x, v, jx, jv)
        find_profile(jx, jv, profile)

    sim = Simulator(KITE, environment=Environment(v_ref=35.0),
                    tether=TetherParameters(segments=segments))
    for _ in range(25):
        sim.step(0.02)
    memory, problem = sim.stepper.memory, sim.stepper.problem
    n2 = memory.y.shape[0] // 2
    x, v = memory.y[:n2].copy(), memory.y[n2:].copy()
    timing = _time_compiled(lambda: jacobian(problem, x, v, memory.jx, memory.jv, memory.profile),
                            repeat)
    h = memory.s[radau.S_HFACT]
    factor = _time_compiled(lambda: radau.factorise(memory, h), repeat)
    return timing * 1000.0, factor * 1000.0


def _time_compiled(call, repeat):
    call()
    t0 = time.perf_counter()
    for _ in range(repeat):
        call()
    return (time.perf_counter() - t0) / repeat


def bench_recording(repeat: int, steps: int = 500, dt: float = 0.02) -> None:
    from kite_sim_ros.io.messages import TOPIC_TYPES, observation_messages
    from kite_sim_ros.io.recorder import BagRecorder
    sim = Simulator(KITE, environment=Environment(v_ref=35.0),
                    solver=SolverSettings(name="radau5ode"))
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


def bench_loop(repeat: int, seconds: float = 60.0) -> None:
    """kite_run's flight (sim/runner.run_scenario) against its solver calls alone."""
    from kite_sim_ros.sim.runner import run_scenario
    from kite_sim_ros.sim.scenario import load_scenario
    flights = (("case1_rigidity", ("odom", "winch/state", "power")), ("pumping_cycles", "none"))
    Simulator(KITE).step(0.02)                 # compile or load outside the timing
    print(f"The loop: kite_run's flight, {seconds:g} s simulated, radau_iia; RTF = simulated / wall "
          f"time of the flight (the compile or cache load before it excluded)")
    print(f"{'scenario':<16}{'recording':<28}{'RTF':>7}{'ms/sim s':>10}{'solver RTF':>12}"
          f"{'solver share':>14}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, record in flights:
            scenario = dataclasses.replace(load_scenario(name), record=record)
            # the solver's share: each step's solver wall time, read off Simulator.step
            solver_time = []
            real = Simulator.step

            def timed(sim, dt, inputs=Inputs()):
                o = real(sim, dt, inputs)
                solver_time.append(o.solver.wall_time)
                return o
            Simulator.step = timed
            try:
                summary = run_scenario(scenario, Path(tmp) / name if record != "none" else None,
                                       duration=seconds)
            finally:
                Simulator.step = real
            flown, wall = summary["sim_time"], summary["wall_time"]
            solver = sum(solver_time[1:])           # the first: run_scenario's warm-up step
            label = ", ".join(record) if record != "none" else "none"
            print(f"{name:<16}{label:<28}{flown / wall:>7.0f}{1000 * wall / flown:>10.1f}"
                  f"{flown / solver:>12.0f}{solver / wall:>14.0%}")
    print("(solver share: the solver calls' part of the flight's wall time; the rest is the "
          "observation,\n the autopilot, the statistics and the recording, in Python)")


def _case1(n: int) -> list:
    return [Simulator(KITE, environment=Environment(v_ref=35.0)) for _ in range(n)]


def _batch_rates(kites: int, threads: int | None, warm: float = 10.0, seconds: float = 4.0,
                 dt: float = 0.02) -> tuple[float, float]:
    """(kite-steps per second of a batch of `kites`, of one Simulator.step at a time), over
    `seconds` of case 1 after `warm` s (the launch transient), in one run."""
    from kite_sim_ros.sim.batch import BatchSimulator
    steps, warm_steps = int(round(seconds / dt)), int(round(warm / dt))
    single = _case1(1)[0]
    for _ in range(warm_steps):
        single.step(dt)
    t0 = time.perf_counter()
    for _ in range(steps):
        single.step(dt)
    single_rate = steps / (time.perf_counter() - t0)
    batch = BatchSimulator(_case1(kites), threads=threads)
    for _ in range(warm_steps):
        batch.step(dt)
    t0 = time.perf_counter()
    for _ in range(steps):
        batch.step(dt)
    rate = kites * steps / (time.perf_counter() - t0)
    batch.close()
    return rate, single_rate


def bench_batch(repeat: int, kites: int | None = None, as_json: bool = False) -> None:
    Simulator(KITE).step(0.02)                 # compile or load outside the timing
    if as_json:
        rate, single = _batch_rates(kites, None)
        print(json.dumps({"kites": kites, "kite_steps_per_s": rate,
                          "single_kite_steps_per_s": single}))
        return
    cores = os.cpu_count() or 1
    print(f"Batch: N {KITE} kites of case 1 (6 segments, v_ref 35 m/s), 20 ms steps, 4 s "
          f"after 10 s of launch; {cores} cores; the state rows only (no Observation objects)")
    print(f"{'kites':>6}{'threads':>8}{'kite-steps/s':>14}{'single':>9}{'x single':>10}"
          f"{'per core':>10}{'ms/sim s':>10}")
    for n in (kites,) if kites else (1, 8, 64):
        for threads in sorted({1, min(cores, n)}):
            rate, single = _batch_rates(n, threads)
            print(f"{n:>6}{threads:>8}{rate:>14.0f}{single:>9.0f}{rate / single:>10.2f}"
                  f"{rate / single / threads:>10.2f}{50_000.0 / rate:>10.2f}")
    print("(single: one Simulator.step at a time, with its Observation, in the same run; x single: "
          "the batch's\n rate over it; per core: that over the threads; ms/sim s: wall ms per "
          "simulated second of one kite,\n the peers' figure: KiteModels.jl KPS4 1.3, "
          "SymbolicAWEModels.jl 2.9)")


def bench_node(repeat: int, seconds: float = 60.0) -> None:
    """kite_sim in a process of its own (realtime, 50 Hz, recording every topic into a bag), its
    compute per step read off its /diagnostics once a second: each window's mean, 99th
    percentile and maximum (the node keeps a second of steps), and the overruns counted."""
    import shutil
    import signal
    import subprocess
    import sys

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor

    domain = 100 + os.getpid() % 100
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    exe = shutil.which("kite_sim", path=os.path.dirname(sys.executable))
    windows = []

    def on_diagnostics(message):
        for status in message.status:
            if status.name.endswith(": step"):
                windows.append({kv.key: kv.value for kv in status.values})

    with tempfile.TemporaryDirectory() as tmp:
        command = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.ros.sim_node"]
        node = subprocess.Popen(command + ["--ros-args", "-p", f"record:={tmp}/bag"], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        listener = rclpy.create_node("benchmark_listener", context=context)
        listener.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 10)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)
        try:
            deadline = time.monotonic() + 120.0          # start-up: a first compile, discovery
            while not windows and time.monotonic() < deadline and node.poll() is None:
                executor.spin_once(timeout_sec=0.1)
            if not windows:
                raise RuntimeError("kite_sim published no diagnostics within 120 s")
            first = len(windows) + 1            # the windows after the first full one
            start = time.monotonic()
            shown = 0
            while time.monotonic() < start + seconds and node.poll() is None:
                executor.spin_once(timeout_sec=0.1)
                if time.monotonic() - start >= shown + 10.0:      # progress every 10 s
                    shown += 10.0
                    print(f"  node: {shown:.0f} / {seconds:g} s measured", flush=True)
        finally:
            node.send_signal(signal.SIGINT)
            node.wait(timeout=60)
            listener.destroy_node()
            rclpy.shutdown(context=context)
    measured = windows[first:]
    if not measured:
        raise RuntimeError("no diagnostics window to measure")
    column = lambda key: np.array([float(w[key]) for w in measured])  # noqa: E731
    overruns = int(float(measured[-1]["overruns"])) - int(float(windows[first - 1]["overruns"]))
    print(f"The node: kite_sim realtime at 50 Hz recording every topic, {len(measured)} s measured "
          "after its first second")
    print(f"{'mean ms':>9}{'p99 ms':>9}{'worst window p99 ms':>21}{'max ms':>9}{'overruns':>10}"
          f"{'RTF':>7}")
    print(f"{column('compute_mean_ms').mean():>9.2f}{np.median(column('compute_p99_ms')):>9.2f}"
          f"{column('compute_p99_ms').max():>21.2f}{column('compute_max_ms').max():>9.2f}"
          f"{overruns:>10d}{column('real_time_factor').mean():>7.2f}")
    print("(compute: a step's solver call, observation, messages, publishing and recording; p99: "
          "the median over\n the one-second windows of each window's 99th percentile; overruns: "
          "steps longer than the 20 ms period)")


SECTIONS = {"particles": bench_particles, "solvers": bench_solvers, "recording": bench_recording,
            "loop": bench_loop, "batch": bench_batch, "node": bench_node}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("sections", nargs="*", help=f"any of {', '.join(SECTIONS)} (default all)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--kites", type=int, help="batch: this many kites only")
    parser.add_argument("--json", action="store_true", help="batch --kites N: one JSON line")
    parser.add_argument("--node-seconds", type=float, default=60.0,
                        help="node: how long to measure (s)")
    args = parser.parse_args()
    unknown = set(args.sections) - set(SECTIONS)
    if unknown:
        parser.error(f"unknown section {', '.join(sorted(unknown))}")
    if args.kites is not None and args.kites < 1:
        parser.error("--kites must be >= 1")
    if args.json and (args.sections != ["batch"] or args.kites is None):
        parser.error("--json is for: batch --kites N --json")
    for name in args.sections or SECTIONS:
        if name == "batch":
            bench_batch(args.repeat, args.kites, args.json)
        elif name == "node":
            bench_node(args.repeat, args.node_seconds)
        else:
            SECTIONS[name](args.repeat)
        if not args.json:
            print()


if __name__ == "__main__":
    main()
