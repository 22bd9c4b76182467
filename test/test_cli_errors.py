"""One error path (issue 17): whatever a user gives the console scripts that they cannot use is
one line on stderr naming the file, the line where known and the field, exit code 2, no
traceback, and nothing half-written."""
import os
import subprocess

import pytest

from processes import console_command
from kite_sim_ros.paths import config_dir

KITE = (config_dir() / "kites" / "ap2_thesis.yaml").read_text()


def run(name, module, *args, cwd=None, timeout=120):
    env = dict(os.environ, ROS_DOMAIN_ID=str(120 + os.getpid() % 40))
    env.pop("KITE_SIM_TRACEBACK", None)
    return subprocess.run(console_command(name, module) + [str(a) for a in args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout, env=env)


def assert_one_line(result, *words):
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    ours = [line for line in lines if not line.startswith("[")]      # rcl's own log lines
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and len(ours) == 1, result.stderr
    for word in words:
        assert word in ours[0], ours[0]


def scenario_with_kite(tmp_path, kite_text, name="bad_kite"):
    (tmp_path / f"{name}.yaml").write_text(kite_text)
    path = tmp_path / "s.yaml"
    path.write_text(f"kite: {tmp_path / name}.yaml\nduration: 1.0\n")
    return path


def edited_kite(old, new):
    assert old in KITE
    return KITE.replace(old, new, 1)


KITE_ERRORS = [   # a kite file error, raised when the simulator loads the kite
    ("negative mass", edited_kite("mass: 33.01", "mass: -33.0"), "mass_properties.mass"),
    ("nan mass", edited_kite("mass: 33.01", "mass: .nan"), "mass_properties.mass"),
    ("text mass", edited_kite("mass: 33.01", "mass: heavy"), "mass_properties.mass"),
    ("tiny span", edited_kite("span: 5.5", "span: 1.0e-300"), "wing.span"),
    ("no wing", "name: x\n", "mass_properties"),
]


@pytest.mark.parametrize("case,text,field", KITE_ERRORS, ids=[k[0] for k in KITE_ERRORS])
def test_a_bad_kite_file_under_kite_run_is_one_line(tmp_path, case, text, field):
    out = tmp_path / "bag"
    result = run("kite_run", "kite_sim_ros.cli.run", scenario_with_kite(tmp_path, text),
                 "--out", out)
    assert_one_line(result, "bad_kite.yaml", field)
    assert not out.exists()


def test_a_bad_aero_table_is_one_line_naming_its_line(tmp_path):
    table = (config_dir() / "aero" / "ap2_ht.csv").read_text().splitlines()
    data = [k for k, line in enumerate(table) if line and not line.startswith(("#", "alpha"))]
    for k, replacement, word in ((data[10], "1.0,nan,0.1,0.0", "finite"),
                                 (data[20], "2.0,0.1,-0.5,0.0", "cd")):
        bad = list(table)
        bad[k] = replacement
        (tmp_path / "bad_ht.csv").write_text("\n".join(bad) + "\n")
        kite = KITE.replace("aero_table: ap2_ht.csv", f"aero_table: {tmp_path / 'bad_ht.csv'}")
        result = run("kite_run", "kite_sim_ros.cli.run", scenario_with_kite(tmp_path, kite),
                     "--no-record")
        assert_one_line(result, f"bad_ht.csv:{k + 1}", word)


def test_bad_scenarios_and_arguments_are_one_line_and_leave_no_bag(tmp_path):
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)) * 4)
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    cases = [
        ((binary,), (str(binary), "not a text file")),
        ((folder,), (str(folder), "folder")),
        (("no_such_scenario",), ("no_such_scenario", "known:")),
        (("case1_rigidity", "--duration", "inf"), ("--duration",)),
        (("case1_rigidity", "--duration", "0.001"), ("--duration", "one control step")),
        (("case1_rigidity", "--set", "a=!!python/object:os.system"), ("--set",)),
        (("case1_rigidity", "--set", "tether.length=["), ("--set",)),
        (("case1_rigidity", "--set", "tether.segments=65"), ("tether.segments", "<= 64")),
        (("case1_rigidity", "--set", "tether.diameter=1.0"), ("tether.diameter", "<= 0.1")),
        (("case1_rigidity", "--set", "initial.elevation_deg=500"), ("initial.elevation_deg",)),
        (("case1_rigidity", "--set", "rate_hz=1e-6"), ("rate_hz", ">= 1")),
        (("case1_rigidity", "--out", a_file / "bag"), ("a_file/bag",)),
        (("case1_rigidity", "--out", "/proc/kite_bag"), ("/proc/kite_bag",)),
    ]
    for args, words in cases:
        short = () if "--duration" in args else ("--duration", "0.2")
        result = run("kite_run", "kite_sim_ros.cli.run", *args, *short, cwd=tmp_path)
        assert_one_line(result, *words)
    assert not (tmp_path / "out").exists()


def test_an_existing_bag_is_not_overwritten_unasked(tmp_path):
    out = tmp_path / "bag"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    result = run("kite_run", "kite_sim_ros.cli.run", "case1_rigidity", "--duration", "0.2",
                 "--out", out)
    assert_one_line(result, str(out), "not empty")
    assert (out / "keep.txt").read_text() == "mine"
    result = run("kite_run", "kite_sim_ros.cli.run", "case1_rigidity", "--duration", "0.2",
                 "--out", out, "--overwrite")
    assert result.returncode == 0 and not (out / "keep.txt").exists()


def test_a_solver_that_fails_the_flight_ends_it_in_seconds_in_one_line(tmp_path):
    # water for air: every step from about 3 s fails; before, each was retried for 1.4 s, for ever
    out = tmp_path / "bag"
    result = run("kite_run", "kite_sim_ros.cli.run", "case1_rigidity", "--duration", "10",
                 "--set", "environment.rho_0=1000.0", "--out", out, timeout=60)
    assert result.returncode == 3, result.stderr
    failure = [line for line in result.stderr.splitlines() if "failed the flight" in line]
    assert len(failure) == 1 and str(out) in failure[0] and "Traceback" not in result.stderr
    assert (out / "metadata.yaml").is_file()          # the bag holds the flight up to then


rclpy = pytest.importorskip("rclpy")


def test_bad_kite_sim_parameters_and_files_are_one_line(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("a: [\n")
    cases = [
        (("-p", "tether.segments:=6.5"), ("tether.segments", "whole number")),
        (("-p", "initial.elevation_deg:=500.0"), ("initial.elevation_deg", "<= 90")),
        (("-p", "command_timeout:=-1.0"), ("command_timeout", "> 0")),
        (("-p", "rate_hz:=0.000001"), ("rate_hz", ">= 1")),
        (("-p", "record:=/etc/passwd/bag"), ("/etc/passwd/bag",)),
        (("--params-file", broken), (str(broken),)),
        (("--params-file", tmp_path / "missing.yaml"), ("missing.yaml",)),
    ]
    for args, words in cases:
        result = run("kite_sim", "kite_sim_ros.ros.sim_node", "--ros-args", *args)
        assert_one_line(result, *words)


def test_ctrl_c_ends_a_flight_cleanly_with_or_without_a_bag(tmp_path):
    import signal
    import time
    for extra in (("--no-record",), ("--out", tmp_path / "bag")):
        command = console_command("kite_run", "kite_sim_ros.cli.run") + [
            "pumping_cycles", "--duration", "600", *map(str, extra)]
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True)
        time.sleep(6.0)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
        assert process.returncode == 128 + signal.SIGINT and "Traceback" not in err, err
        assert "sim time" in out                  # the summary of what was flown
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
