"""Property tests (hypothesis): whatever comes in, nothing breaks.

- any JointState content into kite_sim's command validator: accepted within the limits, or
  refused in a short line, never an exception;
- any YAML document, and random edits of the shipped files, into every loader: it loads, or it
  raises ConfigError naming the file and a field, never another exception;
- any sequence of commands into the Simulator: every observation finite, or the failure
  reported (the state then frozen as it was).
Bounded in time: a fixed number of examples each, no deadline per example (numba's first call).
"""
import math
from pathlib import Path
from types import SimpleNamespace as Msg

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kite_sim_ros.control.commands import CommandLimits, Inputs
from kite_sim_ros.io.aero_files import read_aero_csv
from kite_sim_ros.io.autopilot_file import load_autopilot
from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.paths import config_dir
from kite_sim_ros.ros.commands import CommandState
from kite_sim_ros.sim.scenario import load_scenario

LIMITS = CommandLimits((math.radians(30),) * 3, reel_out=8.0, reel_in=8.0, max_force=8000.0)
QUICK = settings(max_examples=150, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324]))
names = st.one_of(st.sampled_from(["aileron", "elevator", "rudder", "winch", "", "flap"]),
                  st.text(max_size=50))


@QUICK
@given(st.lists(st.tuples(st.booleans(), st.lists(names, max_size=12),
                          st.lists(numbers, max_size=12), st.lists(numbers, max_size=3),
                          st.lists(numbers, max_size=3)), max_size=20))
def test_any_joint_state_is_taken_within_the_limits_or_refused_in_a_short_line(messages):
    state = CommandState(LIMITS, timeout=0.25)
    for k, (surfaces, n, position, velocity, effort) in enumerate(messages):
        msg = Msg(name=n, position=position, velocity=velocity, effort=effort)
        take = state.surfaces_message if surfaces else state.winch_message
        reason = take(msg, now=0.01 * k)
        assert reason is None or (isinstance(reason, str) and len(reason) < 300)
        now = state.current(0.01 * k)
        assert all(math.isfinite(d) and abs(d) <= math.radians(30) for d in now.deflections)
        if now.winch_speed is not None:
            assert -8.0 <= now.winch_speed <= 8.0
        if now.winch_force is not None:
            assert 0.0 <= now.winch_force <= 8000.0
        assert (now.winch_speed is None) != (now.winch_force is None)
    counted = state.counters
    assert counted.accepted + counted.refused == len(messages)


# --- loaders ---------------------------------------------------------------------------------

scalars = st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=20))
documents = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=12), inner, max_size=4)),
    max_leaves=12)


def _loads_or_names_a_field(load, path):
    try:
        load(path)
    except ConfigError as e:
        assert str(path) in str(e) and e.field, str(e)


def _paths(tree, prefix=()):
    """Every key path of a parsed YAML document."""
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield prefix + (key,)
            yield from _paths(value, prefix + (key,))


def _edited(tree, path, value):
    if not path:
        return value
    out = dict(tree)
    out[path[0]] = _edited(tree[path[0]], path[1:], value) if len(path) > 1 else value
    return out


LOADERS = {"scenario": load_scenario, "kite": lambda p: load_kite(p, check_tables=False)}
SHIPPED = {"scenario": sorted((config_dir() / "scenarios").glob("*.yaml")),
           "kite": sorted((config_dir() / "kites").glob("*.yaml"))}


@pytest.mark.parametrize("kind", LOADERS)
@QUICK
@given(document=documents)
def test_any_yaml_document_loads_or_names_a_field(tmp_path, kind, document):
    path = tmp_path / "any.yaml"
    path.write_text(yaml.safe_dump(document))
    _loads_or_names_a_field(LOADERS[kind], path)


@pytest.mark.parametrize("kind", LOADERS)
@QUICK
@given(data=st.data(), value=documents)
def test_a_random_edit_of_a_shipped_file_loads_or_names_a_field(tmp_path, kind, data, value):
    shipped = data.draw(st.sampled_from(SHIPPED[kind]))
    tree = yaml.safe_load(Path(shipped).read_text())
    key_path = data.draw(st.sampled_from(list(_paths(tree))))
    path = tmp_path / shipped.name
    path.write_text(yaml.safe_dump(_edited(tree, key_path, value)))
    _loads_or_names_a_field(LOADERS[kind], path)


@QUICK
@given(st.binary(max_size=200))
def test_any_bytes_as_a_scenario_load_or_name_the_file(tmp_path, raw):
    path = tmp_path / "raw.yaml"
    path.write_bytes(raw)
    _loads_or_names_a_field(load_scenario, path)


# --- the simulator ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def simulator():
    from kite_sim_ros import Environment, Simulator
    return Simulator("ap2_thesis", environment=Environment(v_ref=9.0))


angles = st.floats(-3.0, 3.0)                       # rad: far beyond the limits too
commands = st.builds(
    lambda a, e, r, speed, force, use_force: Inputs(
        a, e, r, winch_speed=None if use_force else speed, winch_force=force if use_force else None),
    angles, angles, angles, st.floats(-100.0, 100.0), st.floats(0.0, 1e12), st.booleans())


@settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(st.tuples(commands, st.integers(1, 25)), min_size=1, max_size=6))
def test_any_command_sequence_gives_finite_observations_or_a_reported_failure(simulator, plan):
    sim = simulator
    sim.reset()
    for inputs, steps in plan:
        for _ in range(steps):
            before = sim.observation
            o = sim.step(0.02, inputs)
            finite = all(np.isfinite(a).all() for a in (o.particle_positions,
                                                         o.particle_velocities))
            finite &= all(math.isfinite(x) for x in (o.tether_force_ground, o.power, o.airspeed))
            assert finite, "a non-finite observation"
            if o.solver.failed:                      # reported, and the state is the last good
                np.testing.assert_array_equal(o.particle_positions, before.particle_positions)
            assert -sim.winch.max_reel_in_speed <= o.winch_set_speed <= sim.winch.max_reel_out_speed


TEXT_LOADERS = {   # kind: loader, shipped files to edit, suffix
    "aero table": (read_aero_csv, sorted((config_dir() / "aero").glob("*_wing.csv"))[:1], ".csv"),
    "thesis text": (lambda p: load_kite(p, check_tables=False),
                    sorted((config_dir() / "kites").glob("*.txt")), ".txt"),
}


@pytest.mark.parametrize("kind", ["aero table", "thesis text"])
@QUICK
@given(data=st.data(), line=st.one_of(st.text(max_size=40), numbers.map(str),
                                      st.sampled_from(["", "nan", "1e400", "a,b,c,d", "0,0,0"])))
def test_a_random_line_edit_of_a_shipped_text_file_loads_or_names_the_file(tmp_path, kind, data,
                                                                          line):
    load, shipped, suffix = TEXT_LOADERS[kind]
    source = data.draw(st.sampled_from(shipped))
    lines = Path(source).read_text().splitlines()
    k = data.draw(st.integers(0, len(lines) - 1))
    lines[k] = line.replace("\n", " ").replace("\r", " ")
    path = tmp_path / f"edited{suffix}"
    path.write_text("\n".join(lines) + "\n")
    try:
        load(path)
    except ConfigError as e:
        assert str(path) in str(e)


@QUICK
@given(document=documents)
def test_any_autopilot_settings_file_loads_or_names_a_field(tmp_path, document):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(document))
    _loads_or_names_a_field(load_autopilot, path)
