"""kite_sweep (issue 20): the grid of its axes, the power-curve statistics of a flight, and
sweeps on Dask distributed (a LocalCluster, and a scheduler with two worker processes started
as a cluster user starts them) that give each run's kite_run --json summary, record what
crashes or raises, and resume with only what is missing."""
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from kite_sim_ros.analysis.cycles import power_curve_statistics
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.sweep.grid import grid, parse_axis, run_name
from kite_sim_ros.sweep.results import read_rows

# what differs between two flights of the same run: how long the machine took
WALL_CLOCK = ("wall_time", "real_time_factor", "startup_time")


# --- the grid -------------------------------------------------------------------------------

def test_a_range_includes_its_stop_and_steps_in_decimals():
    axis = parse_axis("environment.v_ref=8:12:0.1")
    assert len(axis.values) == 41 and axis.values[0] == 8.0 and axis.values[-1] == 12.0
    assert 9.3 in axis.values                     # not 9.299999999999999, as 8 + 13 * 0.1 gives
    assert parse_axis("tether.segments=6:12:2").values == (6, 8, 10, 12)
    assert all(isinstance(v, int) for v in parse_axis("tether.segments=6:12:2").values)
    assert parse_axis("x=1:2:0.4").values == (1.0, 1.4, 1.8)        # STOP where a step lands


def test_a_list_axis_reads_its_values_as_yaml_and_bad_axes_are_refused():
    assert parse_axis("environment.profile=log,fitted").values == ("log", "fitted")
    assert parse_axis("a=1e-3,2").values == (0.001, 2)
    for bad, said in [("v_ref", "give KEY"), ("a=1:2", "START:STOP:STEP"), ("a=1:2:0", "positive"),
                      ("a=2:1:1", "below START"), ("a=x:2:1", "not a number"),
                      ("a=1:nan:1", "finite"), ("a=1,1", "repeats"), ("a=0:1e9:1", "at most")]:
        with pytest.raises(ValueError, match=said):
            parse_axis(bad)


def test_the_grid_is_the_product_of_the_axes_named_by_their_values():
    points = grid([parse_axis("a.b=1,2"), parse_axis("c=x,y,z")])
    assert len(points) == 6 and points[1] == {"a.b": 1, "c": "y"}     # the last axis fastest
    assert run_name(points[1]) == "a.b=1,c='y'"
    assert len({run_name(p) for p in points}) == 6
    with pytest.raises(ValueError, match="twice"):
        grid([parse_axis("a=1,2"), parse_axis("a=3")])


# --- a flight's power-curve statistics -----------------------------------------------------------

def _cycle(duration, e_net, outside=0.0, controlled=10.0, height=200.0):
    return {"duration": duration, "energy_net": e_net, "mean_power_cycle": e_net / duration,
            "energy_reel_out": e_net + 1.0, "energy_reel_in": 1.0, "time_outside_band": outside,
            "time_force_controlled": controlled, "height_mean": height}


def test_the_mean_cycle_power_is_the_net_energy_over_the_cycles_time():
    # 100 kJ in 50 s and 300 kJ in 150 s: 2 kW, not the mean of 2 and 2 ... nor of 1 and 3 kW
    cycles = [_cycle(50.0, 1e5, height=150.0), _cycle(150.0, 3e5, outside=1.0, height=250.0),
              _cycle(100.0, 1e5)]
    environment = Environment(v_ref=9.0, profile="power", alpha=0.2)
    s = power_curve_statistics(cycles, environment.wind_speed, flight_height=999.0)
    assert s["cycles"] == 3 and s["positive_cycles_in_a_row"] == 3
    assert s["mean_cycle_power"] == pytest.approx(5e5 / 300.0)
    assert (s["cycle_power_min"], s["cycle_power_max"]) == pytest.approx((1e3, 2e3))
    assert s["band_fraction"] == pytest.approx(1.0 - 1.0 / 30.0)
    # the operating height is the cycles' time-weighted mean; the wind is the profile's there
    height = (50 * 150.0 + 150 * 250.0 + 100 * 200.0) / 300.0
    assert s["height_mean"] == pytest.approx(height)
    assert s["wind_at_height"] == pytest.approx(9.0 * (height / 6.0) ** 0.2)


def test_a_losing_cycle_breaks_the_streak_and_no_cycle_gives_nothing():
    cycles = [_cycle(10.0, 1.0), _cycle(10.0, -1.0), _cycle(10.0, 1.0), _cycle(10.0, 1.0)]
    assert power_curve_statistics(cycles, lambda z: 1.0, 0.0)["positive_cycles_in_a_row"] == 2
    none = power_curve_statistics([], Environment().wind_speed, flight_height=100.0)
    assert none["cycles"] == 0 and none["mean_cycle_power"] is None
    assert none["band_fraction"] is None
    assert none["wind_at_height"] == pytest.approx(Environment().wind_speed(100.0))


# --- sweeps on Dask ----------------------------------------------------------------------------

# four runs with a complete pumping cycle each (the first ends at about 125 s)
PUMPING = ["pumping_cycles", "--duration", "140", "--axis", "environment.v_ref=9.2:9.3:0.1",
           "--axis", "autopilot.cycle.max_length=470,490"]


def _sweep(args, capsys):
    from kite_sim_ros.cli.sweep import main
    code = main(args)
    out, err = capsys.readouterr()
    assert code == 0, err
    return out, err


def _kite_run_summary(point: dict, duration: str, capsys) -> dict:
    from kite_sim_ros.cli.run import main
    sets = [item for key, value in point.items() for item in ("--set", f"{key}={value}")]
    assert main(["pumping_cycles", "--json", "--no-record", "--duration", duration, *sets]) == 0
    return json.loads(capsys.readouterr().out)


def _same_statistics(row: dict, summary: dict) -> None:
    """Every statistic of the row is the summary's, to the bit: the same compiled code on the same
    inputs (the LU is numba's own loop, no threaded BLAS) leaves no room for a difference."""
    keys = [k for k in row if k in summary and k not in WALL_CLOCK]
    assert len(keys) > 35
    for key in keys:
        expected = summary[key]
        if isinstance(expected, float) and not math.isfinite(expected):
            expected = None                              # a table cell holds no NaN
        assert row[key] == expected, key


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "local"
    from kite_sim_ros.cli.sweep import main
    assert main([*PUMPING, "--workers", "2", "--out", str(out)]) == 0
    return out


def test_a_sweep_on_a_local_cluster_gives_each_runs_kite_run_summary(local_sweep, capsys):
    capsys.readouterr()
    rows = read_rows(local_sweep)
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    assert all(r["cycles"] >= 1 for r in rows)
    by_point = {(r["environment.v_ref"], r["autopilot.cycle.max_length"]): r["cycles"]
                for r in rows}
    for v_ref in {v for v, _ in by_point}:      # a shorter stroke: as many cycles or more
        assert by_point[v_ref, 470.0] >= by_point[v_ref, 490.0]
    for row in rows:
        point = {"environment.v_ref": row["environment.v_ref"],
                 "autopilot.cycle.max_length": row["autopilot.cycle.max_length"]}
        _same_statistics(row, _kite_run_summary(point, "140", capsys))
    # the two files hold the same table; the figures are drawn
    csv = (local_sweep / "results.csv").read_text().splitlines()
    assert len(csv) == 5 and csv[0].startswith('"environment.v_ref","autopilot.cycle.max_length"')
    for name in ("power_curve.png", "forces_and_speeds.png", "success_map.png"):
        assert (local_sweep / name).read_bytes()[:4] == b"\x89PNG"


@pytest.fixture
def dask_cluster(tmp_path):
    """`dask scheduler` and two `dask worker` processes on localhost, as a cluster user starts
    them; yields the scheduler's address."""
    dask = str(Path(sys.executable).parent / "dask")
    file = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    processes = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                   "--scheduler-file", str(file), *common],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60.0
        while not file.is_file() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert file.is_file(), "the Dask scheduler did not start"
        for _ in range(2):
            processes.append(subprocess.Popen(
                [dask, "worker", "--scheduler-file", str(file), "--nthreads", "1",
                 "--nworkers", "1", *common], stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, env=os.environ.copy()))
        yield json.loads(file.read_text())["address"]
    finally:
        for p in reversed(processes):
            p.terminate()
        for p in processes:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_the_same_sweep_on_a_scheduler_and_two_workers_gives_the_same_rows(
        local_sweep, dask_cluster, tmp_path, capsys):
    from distributed import Client
    _sweep([*PUMPING, "--scheduler", dask_cluster, "--out", str(tmp_path / "remote")], capsys)
    with Client(dask_cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
    local = {r["run"]: r for r in read_rows(local_sweep)}
    remote = {r["run"]: r for r in read_rows(tmp_path / "remote")}
    assert local.keys() == remote.keys()
    for name, row in remote.items():
        _same_statistics(row, local[name])


def test_the_same_sweep_with_two_kites_per_task_through_the_batch_gives_the_same_rows(
        local_sweep, tmp_path, capsys):
    _sweep([*PUMPING, "--workers", "2", "--kites-per-task", "2", "--out", str(tmp_path / "b")],
           capsys)
    local = {r["run"]: r for r in read_rows(local_sweep)}
    batched = {r["run"]: r for r in read_rows(tmp_path / "b")}
    assert local.keys() == batched.keys()
    for name, row in batched.items():
        _same_statistics(row, local[name])


def test_tasks_keep_the_runs_order_and_one_control_rate_each():
    from types import SimpleNamespace
    from kite_sim_ros.sweep.engine import tasks
    runs = [(f"r{k}", SimpleNamespace(rate_hz=50.0 if k != 2 else 100.0)) for k in range(6)]
    assert [[name for name, _ in task] for task in tasks(runs, 2)] == [
        ["r0", "r1"], ["r3", "r4"], ["r5"], ["r2"]]
    assert [len(task) for task in tasks(runs, 1)] == [1] * 6


# a glide from 10 m: at 22 m/s it is steady for the 2 s; untrimmed, falling at 20 m/s, it
# crashes; at 3 m/s no glide exists and the run raises on its worker; -5 m/s is refused
GLIDES = ["case5_ap2_glide", "--duration", "2", "--workers", "2",
          "--set", "initial.position=[0.0, 0.0, 10.0]", "--set", "initial.velocity=[-20.0, 0.0, -20.0]"]


def test_a_run_that_crashes_or_raises_is_a_row_and_resume_flies_only_whats_missing(
        tmp_path, capsys):
    out = str(tmp_path / "glides")
    _sweep([*GLIDES, "--axis", "initial.trim_airspeed=3,22", "--out", out], capsys)
    first = {r["run"]: r for r in read_rows(tmp_path / "glides")}
    assert first["initial.trim_airspeed=3"]["status"] == "failed"
    assert "InitialStateError: the kite finds no steady glide at 3 m/s" in \
        first["initial.trim_airspeed=3"]["error"]
    assert first["initial.trim_airspeed=22"]["status"] == "ok"
    # without --resume an earlier sweep is not overwritten
    from kite_sim_ros.cli.sweep import main
    assert main([*GLIDES, "--axis", "initial.trim_airspeed=3,22", "--out", out]) == 2
    assert "--resume" in capsys.readouterr().err
    _, err = _sweep([*GLIDES, "--axis", "initial.trim_airspeed=3,22,none,-5", "--resume",
                     "--out", out], capsys)
    assert "2 done before, 1 refused, 1 to fly" in err
    rows = {r["run"]: r for r in read_rows(tmp_path / "glides")}
    assert len(rows) == 4
    for name, row in first.items():                 # not flown again: the same wall time
        assert rows[name]["wall_time"] == row["wall_time"] and rows[name]["error"] == row["error"]
    assert rows["initial.trim_airspeed='none'"]["status"] == "crashed"
    refused = rows["initial.trim_airspeed=-5"]
    assert refused["status"] == "failed" and "initial.trim_airspeed: must be > 0.0" in refused["error"]


def test_a_sweep_that_cannot_run_is_refused_in_one_line(tmp_path, capsys):
    from kite_sim_ros.cli.sweep import main
    out = str(tmp_path / "s")
    for args, said in [(["--axis", "environment.v_ref=-2,-1"], "v_ref: must be >= 0.0"),
                       (["--axis", "environment.no_such_key=1,2"], "no_such_key"),
                       (["--axis", "environment.v_ref=1:2"], "START:STOP:STEP"),
                       ([], "at least one axis"),
                       (["--axis", "environment.v_ref=1", "--workers", "0"], "--workers")]:
        assert main(["case5_ap2_glide", *args, "--out", out]) == 2, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and said in err[0], err


def test_a_stopped_sweep_keeps_what_finished_and_resume_goes_on(tmp_path):
    # SIGTERM (a batch system's stop) as SIGINT: the runs under way are cancelled, the rows of
    # the finished ones stay, the exit code says which signal; --resume flies the rest
    import signal
    out = tmp_path / "stopped"
    args = [str(Path(sys.executable).parent / "kite_sweep"), "pumping_cycles", "--duration", "60",
            "--axis", "environment.v_ref=8:10:0.5", "--workers", "2", "--out", str(out)]
    sweep = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240.0
    while not read_rows_safely(out) and time.monotonic() < deadline:
        time.sleep(0.5)
    sweep.send_signal(signal.SIGTERM)
    _, err = sweep.communicate(timeout=120)
    assert sweep.returncode == 128 + signal.SIGTERM, err
    kept = read_rows(out)
    assert 1 <= len(kept) < 5 and "--resume goes on" in err
    finished = subprocess.run([*args, "--resume"], capture_output=True, text=True, timeout=600)
    assert finished.returncode == 0, finished.stderr
    rows = {r["run"]: r for r in read_rows(out)}
    assert len(rows) == 5 and {r["status"] for r in rows.values()} == {"ok"}
    for row in kept:                                 # not flown again
        assert rows[row["run"]]["wall_time"] == row["wall_time"]


def read_rows_safely(folder):
    """The rows so far, [] while the first is being written."""
    try:
        return read_rows(folder)
    except OSError:
        return []


def test_a_batch_task_flies_a_run_of_another_solver_alone():
    # the batch steps radau_iia only: a task that holds a Radau5DAE run flies that one alone,
    # and each row is the one its run gives by itself
    from kite_sim_ros.sim.scenario import load_scenario
    from kite_sim_ros.sweep.flight import fly, fly_batch
    runs = [load_scenario("case1_rigidity", {"duration": 1.0, "solver": {"name": name}})
            for name in ("radau_iia", "radau5dae", "radau_iia")]
    together = fly_batch(runs)
    assert [r["status"] for r in together] == ["ok"] * 3
    for row, scenario in zip(together, runs):
        alone = fly(scenario)
        for key in set(alone) - set(WALL_CLOCK):
            assert row[key] == alone[key], key
