"""kite_describe: the console script prints the thesis' tables, and JSON that carries them."""
import json
import os
import shutil
import subprocess
import sys

import pytest


def run_describe(*args, cache):
    exe = shutil.which("kite_describe", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.cli.describe"]
    env = {**os.environ, "KITE_SIM_CACHE": str(cache)}
    return subprocess.run(cmd + list(args), capture_output=True, text=True, env=env, timeout=120)


def test_json_carries_the_thesis_values(tmp_path):
    out = run_describe("ap2_thesis", "--json", cache=tmp_path)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert [p["name"] for p in d["particles"]] == ["m0", "m1", "m2", "m3", "m4", "m5"]
    masses = [p["mass"] for p in d["particles"]]
    assert masses == pytest.approx([4.218, 2.713, 11.429, 11.429, 2.416, 0.807], abs=0.002)
    assert d["particles"][5]["position"] == pytest.approx([-1.903, 0.0, -0.306], abs=6e-4)
    assert len(d["links"]) == 13 and all(len(link) == 2 for link in d["links"])
    mp = d["mass_properties"]
    assert set(mp) == {"mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "cg"}
    assert mp["mass"]["input"] == 33.01 and mp["mass"]["model"] == pytest.approx(33.012, abs=1e-3)
    assert mp["Izz"]["model"] == pytest.approx(59.298, abs=1.5e-3)
    assert mp["cg"]["model"][2] == pytest.approx(-0.0075, abs=2e-4)
    assert d["from_cache"] is False
    again = json.loads(run_describe("ap2_thesis", "--json", cache=tmp_path).stdout)
    assert again["from_cache"] is True and again["particles"] == d["particles"]


def test_text_output_is_the_thesis_tables(tmp_path):
    out = run_describe("sgs136", cache=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "Table 5.3" in out.stdout and "Table 5.4" in out.stdout
    assert "m5-m4" in out.stdout and "zcg" in out.stdout


def test_bad_kite_fails_with_a_message_not_a_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nmass_properties: {mass: 0}\n")
    out = run_describe(str(bad), cache=tmp_path)
    assert out.returncode == 2
    assert str(bad) in out.stderr and "mass_properties.mass" in out.stderr
    assert "Traceback" not in out.stderr
