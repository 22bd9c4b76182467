"""Scenarios and kite_run: the schema, the command schedule, and flights read back from bags."""
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from kite_sim_ros.control.schedule import ControlRow, ControlSchedule
from kite_sim_ros.io.messages import STATIC_TOPIC_TYPES, TOPIC_TYPES, absolute
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.paths import config_dir
from kite_sim_ros.sim.scenario import load_scenario

SCENARIOS = sorted(p.stem for p in (config_dir() / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("name", SCENARIOS)
def test_shipped_scenarios_load(name):
    scenario = load_scenario(name)
    assert scenario.duration > 0 and scenario.description


def test_the_thesis_scenarios_are_shipped():
    assert {"case1_rigidity", "case5_ap2_glide", "case6_stall", "sgs136_glide"} <= set(SCENARIOS)


def _scenario(tmp_path, text):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return path


BAD = [
    ("kite: ap2\nduraton: 5\n", "duraton", "unknown key"),
    ("kite: ap2\nduration: -5\n", "duration", "> 0"),
    ("kite: ap2\nrate_hz: fast\n", "rate_hz", "number"),
    ("kite: ap2\nenvironment: {v_ref: 6.92, profile: cubic}\n", "environment.profile", "one of"),
    ("kite: ap2\ntether: {segments: 0}\n", "tether.segments", ">= 1"),
    ("kite: ap2\ncontrols:\n  - {t: 0, winch_speed: 1, winch_force: 900}\n", "controls[0].winch_speed",
     "not both"),
    ("kite: ap2\ncontrols:\n  - {t: 5}\n  - {t: 1}\n", "controls", "time order"),
    ("kite: ap2\ncontrols:\n  - {t: 0, flaps_deg: 3}\n", "controls[0].flaps_deg", "unknown key"),
    ("kite: ap2\nrecord: [odom, gps]\n", "record", "unknown topic"),
    ("kite: ap2\ncontrols:\n  - {t: 0}\nautopilot: {}\n", "autopilot", "not both"),
    ("kite: ap2\ntether: none\nautopilot: {}\n", "autopilot", "tethered"),
    # a file name that names nothing (hypothesis found these ending in tracebacks)
    ("kite: ''\n", "kite", "must name a kite"),
    ("kite: '0'\n", "kite", "no such file"),
    ("kite: ap2\nautopilot: '0'\n", "autopilot", "no such file"),
    ("kite: ap2\nautopilot: ''\n", "autopilot", "must name a settings file"),
    ("kite: ap2\nautopilot: {file: ''}\n", "autopilot.file", "must name a settings file"),
    ("kite: ap2\ninitial: {elevation_deg: -45}\n", "initial.elevation_deg", ">= 0"),
    ("kite: ap2\ntether: none\ninitial: {position: [0, 0]}\n", "initial.position", "3 values"),
]


@pytest.mark.parametrize("text,field,words", BAD, ids=[b[1] for b in BAD])
def test_a_bad_scenario_names_the_key(tmp_path, text, field, words):
    path = _scenario(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.field == field and words in str(info.value) and str(path) in str(info.value)


def test_overrides_replace_single_keys_and_are_checked_like_the_file(tmp_path):
    # what kite_sweep flies: the scenario with a wind and a controller variant
    s = load_scenario("pumping_cycles", {"environment": {"v_ref": 9.0},
                                         "autopilot": {"power": {"force_alpha": {"ceiling": 0.97}}}})
    plain = load_scenario("pumping_cycles")
    assert s.environment.v_ref == 9.0 and s.environment.z_ref == plain.environment.z_ref
    assert s.autopilot.power.force_alpha.ceiling == 0.97
    # only that key: the reel-out's own gains and pattern stay the autopilot's (they are not a
    # PhaseSettings()'s; a partial mapping had rebuilt the whole phase from the class's
    # defaults, α never giving way, until kite_sweep showed it)
    import dataclasses
    power = plain.autopilot.power
    assert s.autopilot.power == dataclasses.replace(
        power, force_alpha=dataclasses.replace(power.force_alpha, ceiling=0.97))
    assert s.autopilot.power.force_alpha.kp == 3.0 and s.autopilot.power.pattern.max_bank_deg == 40.0
    assert s.autopilot.reel_in == plain.autopilot.reel_in
    assert s.autopilot.cycle == plain.autopilot.cycle          # the file's own overrides stay
    (tmp_path / "mine.yaml").write_text("cycle: {enabled: true}\n")    # a settings file of one's own
    named = tmp_path / "named.yaml"                             # `autopilot: FILE` takes keys too
    named.write_text("kite: ap2\ntether: {length: 200.0}\nautopilot: mine.yaml\n")
    flown = load_scenario(named, {"autopilot": {"start": "park"}}).autopilot
    assert flown.start == "park" and flown.cycle.enabled
    with pytest.raises(ConfigError, match=r"pumping_cycles.yaml: autopilot.power.force_alpha.ceilin: unknown key"):
        load_scenario("pumping_cycles", {"autopilot": {"power": {"force_alpha": {"ceilin": 0.97}}}})


def test_rows_hold_ramp_and_keep_left_out_keys():
    schedule = ControlSchedule([ControlRow(0.0, aileron_deg=2.0, winch_speed=1.0),
                                ControlRow(10.0, elevator_deg=-4.0, ramp=True),
                                ControlRow(12.0, winch_force=900.0)])
    assert schedule.at(5.0).aileron_deg == 2.0
    assert schedule.at(5.0).elevator_deg == pytest.approx(-2.0)      # half way up the ramp
    assert schedule.at(10.5).elevator_deg == -4.0 and schedule.at(10.5).aileron_deg == 2.0
    assert schedule.at(10.5).winch_speed == 1.0
    late = schedule.inputs_at(20.0)
    assert late.winch_force == 900.0 and late.winch_speed is None
    assert late.elevator == pytest.approx(math.radians(-4.0))


def kite_run(*args):
    exe = shutil.which("kite_run", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.cli.run"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, timeout=600)


def read_bag(folder):
    """{topic: [(time s, message)]}"""
    data = {}
    with AnyReader([Path(folder)]) as reader:
        for connection, t, raw in reader.messages():
            data.setdefault(connection.topic, []).append((t / 1e9, reader.deserialize(raw, connection.msgtype)))
    return data


@pytest.fixture(scope="module")
def glide_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "glide"
    result = kite_run("case5_ap2_glide", "--out", out, "--duration", 8, "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout), read_bag(out)


def test_kite_run_records_every_topic_and_its_summary_agrees(glide_run):
    summary, bag = glide_run
    assert set(bag) == {absolute(t) for t in {**TOPIC_TYPES, **STATIC_TOPIC_TYPES}}
    # the bag says what flew (the figures' titles come from it)
    from kite_sim_ros.analysis.bag_data import read_flight
    info = read_flight(summary["bag"]).info
    assert info["scenario"] == "case5_ap2_glide" and info["kite"] == "ap2_thesis"
    assert info["wind"].startswith("wind ") and "m/s at" in info["wind"]
    assert bag["/odom"][-1][0] == pytest.approx(summary["sim_time"]) == pytest.approx(8.0)
    speeds = [m.data for _, m in bag["/telemetry/airspeed"][1:]]
    assert max(speeds) == pytest.approx(summary["airspeed_max"])
    assert min(speeds) == pytest.approx(summary["airspeed_min"])
    alphas = [math.degrees(m.data) for _, m in bag["/telemetry/angle_of_attack"][1:]]
    assert max(alphas) == pytest.approx(summary["alpha_max_deg"])
    assert summary["real_time_factor"] > 0 and not summary["crashed"]


def test_the_glide_read_back_from_its_bag_has_glide_ratio_equal_to_lift_over_drag(glide_run):
    _, bag = glide_run
    times = np.array([t for t, _ in bag["/odom"]])
    pos = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                    for _, m in bag["/odom"]])
    wind = np.array([[m.vector.x, m.vector.y, m.vector.z] for _, m in bag["/wind"]])
    late = times > 4.0
    velocity = np.gradient(pos, times, axis=0)[late] - wind[late]
    glide_ratio = np.mean(np.hypot(velocity[:, 0], velocity[:, 1]) / -velocity[:, 2])
    lift_to_drag = np.mean([m.data for t, m in bag["/telemetry/lift_to_drag"] if t > 4.0])
    assert glide_ratio == pytest.approx(lift_to_drag, rel=0.03)


def test_kite_run_refuses_a_bad_scenario_with_its_key(tmp_path):
    path = _scenario(tmp_path, "kite: ap2\nduration: 0\n")
    result = kite_run(path, "--no-record")
    assert result.returncode == 2 and "duration" in result.stderr and "Traceback" not in result.stderr


def test_kite_run_takes_overrides_and_refuses_a_bad_one_with_its_key():
    result = kite_run("case4_reelout", "--no-record", "--json", "--set", "duration=0.5",
                      "--set", "autopilot.power.alpha_deg=4.0")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["sim_time"] == pytest.approx(0.5)
    bad = kite_run("case4_reelout", "--no-record", "--set", "autopilot.power.alpha_dg=4.0")
    assert bad.returncode == 2 and "autopilot.power.alpha_dg: unknown key" in bad.stderr
    malformed = kite_run("case4_reelout", "--no-record", "--set", "duration")
    assert malformed.returncode == 2 and "KEY=VALUE" in malformed.stderr
    assert "Traceback" not in bad.stderr + malformed.stderr


def kite_plot(*args):
    exe = shutil.which("kite_plot", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.cli.plot"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def rigidity_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "case1"
    result = kite_run("case1_rigidity", "--out", out, "--duration", 10, "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout), out


def test_kite_plot_draws_every_figure_and_a_summary_that_agrees_with_the_run(rigidity_run, tmp_path):
    summary, bag = rigidity_run
    result = kite_plot(bag, "--out", tmp_path / "plots")
    assert result.returncode == 0, result.stderr
    for name in ("trajectory.png", "time_histories.png", "power_and_tether.png", "mass_properties.png"):
        png = (tmp_path / "plots" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000, name
    from_bag = json.loads((tmp_path / "plots" / "summary.json").read_text())
    for key, value in from_bag.items():
        assert value == pytest.approx(summary[key], rel=1e-9, abs=1e-9), key


def test_the_rigidity_case_read_back_from_its_bag_stays_rigid(rigidity_run):
    _, bag = rigidity_run
    data = read_bag(bag)
    for name in ("Ixx", "Iyy", "Izz"):
        values = np.array([m.data for _, m in data[f"/telemetry/{name}"]])
        assert np.abs(values / values[0] - 1).max() < 1e-3, name
    cg_x = np.array([m.data for _, m in data["/telemetry/cg_x"]])
    assert np.abs(cg_x - cg_x[0]).max() < 1e-3
    # thesis §7.1 case 1: "Ixz 1.5 %"
    ixz = np.array([m.data for _, m in data["/telemetry/Ixz"]])
    assert 0.005 < np.abs(ixz / ixz[0] - 1).max() < 0.03


def test_kite_plot_refuses_what_is_not_a_bag(tmp_path):
    result = kite_plot(tmp_path / "nothing")
    assert result.returncode == 2 and "cannot read" in result.stderr


def test_a_kite_run_killed_mid_run_leaves_a_bag_that_opens(tmp_path):
    exe = shutil.which("kite_run", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.cli.run"]
    out = tmp_path / "killed"
    run = subprocess.Popen(cmd + ["case1_rigidity", "--out", str(out)], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    bag = out / "killed_0.mcap"
    while not (bag.exists() and bag.stat().st_size) and time.monotonic() < deadline:
        time.sleep(0.1)                                    # until the first flush
    time.sleep(4.0)                                        # several flushes into the flight
    run.kill()
    run.wait()
    data = read_bag(out)
    odom = [t for t, _ in data["/odom"]]
    assert len(odom) > 50 and odom == sorted(odom)
    # every topic got the same steps, but for at most the last flush interval's worth
    counts = {topic: len(messages) for topic, messages in data.items()
              if topic not in STATIC_TOPIC_TYPES}
    assert max(counts.values()) - min(counts.values()) <= 1


def test_kite_run_announces_a_compile_and_keeps_it_out_of_the_flights_time(tmp_path):
    # before: 23 s of silent compile, counted in the wall time (a 20 s flight "0.5x real time")
    env = {**os.environ, "KITE_SIM_NUMBA_BASE": str(tmp_path / "numba")}   # nothing compiled
    env.pop("NUMBA_CACHE_DIR", None)
    exe = shutil.which("kite_run", path=os.path.dirname(sys.executable))
    cmd = ([exe] if exe else [sys.executable, "-m", "kite_sim_ros.cli.run"]) + [
        "case5_ap2_glide", "--no-record", "--duration", "2", "--json"]
    runs = [subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env)
            for _ in range(2)]
    for run in runs:
        assert run.returncode == 0, run.stderr
        # stderr is not a terminal here: the progress still says how far it got
        assert "s sim done in" in run.stderr
    cold, warm = (json.loads(r.stdout) for r in runs)
    assert "compiling the model" in runs[0].stderr and "compiling" not in runs[1].stderr
    for summary in (cold, warm):
        assert summary["real_time_factor"] == pytest.approx(summary["sim_time"] / summary["wall_time"])
    # the compile is the start-up's, not the flight's
    assert cold["startup_time"] > cold["wall_time"] and cold["startup_time"] > warm["startup_time"]
