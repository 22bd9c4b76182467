"""One configuration tree: every setting declared once with its bounds and a doc, the same
checks from a file, from Python and from ROS parameters, kite_sim's parameters declared from the
tree, and docs/settings.md generated from it."""
import dataclasses
import importlib.util
from pathlib import Path

import pytest

from processes import ros_context_fixture
from kite_sim_ros.control.autopilot import AutopilotSettings
from kite_sim_ros.control.keyboard_pilot import KeyboardSettings
from kite_sim_ros.control.schedule import ControlRow
from kite_sim_ros.control.teleop import TeleopSettings
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.model.fields import SettingError, doc_of, hints, optional_base
from kite_sim_ros.model.kite import KiteDefinition
from kite_sim_ros.sim.initial_state import InitialState
from kite_sim_ros.sim.scenario import Scenario

ROOT = Path(__file__).resolve().parent.parent


def settings_classes(cls, seen=None):
    """cls and every settings dataclass reachable through its fields."""
    seen = set() if seen is None else seen
    if cls in seen:
        return seen
    seen.add(cls)
    for f in dataclasses.fields(cls):
        tp, _ = optional_base(hints(cls)[f.name])
        for candidate in (tp, *getattr(tp, "__args__", ())):
            if dataclasses.is_dataclass(candidate):
                settings_classes(candidate, seen)
    return seen


TREES = (Scenario, AutopilotSettings, TeleopSettings, KeyboardSettings, ControlRow, KiteDefinition)


@pytest.mark.parametrize("root", TREES, ids=lambda c: c.__name__)
def test_every_setting_has_a_doc_and_checks_itself(root):
    for cls in settings_classes(root):
        assert hasattr(cls, "__post_init__"), f"{cls.__name__} does not check itself"
        for f in dataclasses.fields(cls):
            assert doc_of(f), f"{cls.__name__}.{f.name} has no doc"


def test_python_checks_the_bounds_a_file_does():
    with pytest.raises(SettingError, match="v_ref: must be >= 0.0"):
        Environment(v_ref=-1.0)
    with pytest.raises(SettingError, match="elevation_deg: must be <= 90.0"):
        InitialState(elevation_deg=500.0)
    with pytest.raises(SettingError, match=r"position: must hold 3 values"):
        InitialState(position=(1.0, 2.0))
    with pytest.raises(SettingError, match="v_ref: must be a number"):
        Environment(v_ref="9")


def test_docs_settings_md_is_generated_from_the_code():
    spec = importlib.util.spec_from_file_location("settings_reference",
                                                  ROOT / "scripts" / "settings_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.DOCS.read_text() == module.render(), \
        "docs/settings.md is stale: run python scripts/settings_reference.py"


rclpy = pytest.importorskip("rclpy")


context = ros_context_fixture(170, 20)


def test_kite_sim_declares_the_scenario_tree_with_docs_and_takes_an_integer_for_a_float(context):
    from rclpy.parameter import Parameter
    from kite_sim_ros.ros.params import leaves
    from kite_sim_ros.ros.sim_node import NOT_PARAMETERS, KiteSimNode, SimNodeSettings
    overrides = [Parameter("environment.v_ref", value=9), Parameter("tether.segments", value=4),
                 Parameter("initial.velocity", value=[1, 2, 3]),
                 Parameter("failsafe.winch", value="hold")]
    node = KiteSimNode(context=context, parameter_overrides=overrides)
    try:
        expected = {name: doc for name, _, doc in leaves(Scenario, Scenario(), skip=NOT_PARAMETERS)}
        expected.update({name: doc for name, _, doc in leaves(SimNodeSettings, SimNodeSettings())})
        declared = node.describe_parameters(list(expected))
        assert [d.description for d in declared] == list(expected.values())
        s = node.scenario
        assert s.environment.v_ref == 9.0 and isinstance(s.environment.v_ref, float)
        assert s.tether.segments == 4 and node.sim.n_segments == 4
        assert s.initial.velocity == (1.0, 2.0, 3.0)
        assert node.settings.failsafe.winch == "hold"
        assert s.environment.z_ref == Environment().z_ref        # the rest: the defaults
    finally:
        node.close()
        node.destroy_node()


def test_a_bad_parameter_names_the_node_and_the_field(context):
    from rclpy.parameter import Parameter
    from kite_sim_ros.io.schema import ConfigError
    from kite_sim_ros.ros.sim_node import KiteSimNode
    with pytest.raises(ConfigError, match="kite_sim parameters: tether.segments: must be a whole"):
        KiteSimNode(context=context, parameter_overrides=[Parameter("tether.segments", value=6.5)])


def test_parameters_set_in_flight_apply_or_are_refused_with_the_reason(context):
    import math
    from rclpy.parameter import Parameter
    from kite_sim_ros.model.dynamics import wind_velocity
    from kite_sim_ros.ros.sim_node import KiteSimNode
    node = KiteSimNode(context=context)
    try:
        sim = node.sim
        before = node._step(0.0) or sim.observation.wind[0]
        v_ref = sim.environment.v_ref
        # the wind, as an integer literal: applied from the next step on
        result, = node.set_parameters([Parameter("environment.v_ref", value=12)])
        assert result.successful, result.reason
        assert sim.environment.v_ref == 12.0 and sim.model.wind.v_ref == 12.0
        node._step(0.0)
        o = sim.observation
        assert o.wind[0] == pytest.approx(float(wind_velocity(o.position[2], sim.model.wind)))
        # one step moves the kite by far less than the profile changes over: the ratio of v_ref
        assert o.wind[0] / before == pytest.approx(12.0 / v_ref, rel=1e-2)
        # what the model is built from is read at start only: refused, and nothing changes
        for name, value in (("tether.length", 250.0), ("kite", "ap2_thesis"),
                            ("time_mode", "fast")):
            result, = node.set_parameters([Parameter(name, value=value)])
            assert not result.successful and "read at start only" in result.reason, name
        assert node.get_parameter("tether.length").value != 250.0
        # a bad value is refused with the field and the bound; the last good one stays
        result, = node.set_parameters([Parameter("environment.v_ref", value=-3.0)])
        assert not result.successful and "v_ref: must be >= 0.0" in result.reason
        assert node.get_parameter("environment.v_ref").value == 12
        assert sim.environment.v_ref == 12.0
        # the failsafe and the timeout at once (one request, one callback)
        result = node.set_parameters_atomically([Parameter("failsafe.winch", value="hold"),
                                       Parameter("command_timeout", value=0.5)])
        assert result.successful
        assert node.commands.failsafe.winch == "hold" and node.commands.timeout == 0.5
        # a new start: at the next reset
        result, = node.set_parameters([Parameter("initial.elevation_deg", value=40.0)])
        assert result.successful
        node._reset()
        assert math.degrees(sim.observation.elevation) == pytest.approx(40.0, abs=0.5)
    finally:
        node.close()
        node.destroy_node()
