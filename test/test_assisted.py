"""Assisted (fly-by-wire) flight: the signs of the stick and of the bank, kite_sim hands-off
(the failsafe levels the wings: the kite stays up; neutral surfaces dive it into the ground),
set points on controls/attitude flown by kite_sim, and a figure of eight flown with a scripted
assisted stick."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from processes import ros_context_fixture
from kite_sim_ros.control.assisted import FlyByWire, StickAttitude, horizon_bank
from kite_sim_ros.control.kite_state import KiteState
from kite_sim_ros.sim.scenario import load_scenario
from kite_sim_ros.sim.simulator import Simulator

DT = 0.02


def test_the_horizon_bank_is_the_roll_right_wing_down_positive():
    # world x downwind, y left, z up = NED turned by pi about x; attitude = world-from-body
    world_from_ned = np.diag([1.0, -1.0, -1.0])

    def attitude(yaw, pitch, roll):        # the aircraft's ZYX Euler angles from NED, deg
        return world_from_ned @ Rotation.from_euler("ZYX", [yaw, pitch, roll],
                                                    degrees=True).as_matrix()
    assert horizon_bank(attitude(0, 0, 0)) == pytest.approx(0.0)
    assert math.degrees(horizon_bank(attitude(0, 0, 30))) == pytest.approx(30.0)   # right down
    # the heading and the pitch do not change it
    assert math.degrees(horizon_bank(attitude(70, 20, -30))) == pytest.approx(-30.0)


def test_the_assisted_stick_has_the_raw_modes_signs():
    stick = StickAttitude()
    left = stick.command(roll_stick=1.0, pitch_stick=0.0)       # + roll stick rolls left
    assert math.degrees(left.bank) == pytest.approx(-45.0)
    forward = stick.command(roll_stick=0.0, pitch_stick=1.0)    # + pitch stick: nose down
    assert math.degrees(forward.angle_of_attack) == pytest.approx(0.0)
    assert math.degrees(stick.command(0.0, -1.0).angle_of_attack) == pytest.approx(10.0)


rclpy = pytest.importorskip("rclpy")


context = ros_context_fixture(190, 20)


def _hands_off(context, *parameters, seconds=30.0):
    """kite_sim (its defaults: the fly scenario) stepped with nobody commanding: the heights
    and whether it crashed."""
    from rclpy.parameter import Parameter
    from kite_sim_ros.ros.sim_node import KiteSimNode
    node = KiteSimNode(context=context, parameter_overrides=[Parameter(n, value=v)
                                                             for n, v in parameters])
    try:
        heights, forces = [], []
        for k in range(int(seconds / DT)):
            node._step(float(k))          # no command has ever come: the failsafe flies
            heights.append(node.sim.observation.height)
            forces.append(node.sim.observation.tether_force_ground)
            if node.sim.frozen:
                break
        return np.array(heights), np.array(forces), node.sim.crashed
    finally:
        node.close()
        node.destroy_node()


def test_kite_sim_hands_off_stays_up_for_30_s_and_neutral_surfaces_would_crash(context):
    # before: the default start was at rest on a slack tether (-13 N); it dived 30 m in 5 s
    heights, forces, crashed = _hands_off(context)
    assert not crashed and heights.min() > 50.0 and len(heights) == 1500
    assert forces[0] > 300.0                           # a taut tether at the start
    # the same start with the surfaces left neutral: the neutral elevator trims the AP2 at
    # α = -1.5 deg, and on the crosswind path gravity turns it down (docs/model.md §8)
    heights, _, crashed = _hands_off(context, ("failsafe.surfaces", "neutral"))
    assert crashed and len(heights) < 1500


def test_kite_sim_flies_bank_and_alpha_set_points_from_controls_attitude(context):
    from types import SimpleNamespace
    from kite_sim_ros.ros.sim_node import KiteSimNode
    node = KiteSimNode(context=context)
    try:
        banks, alphas = [], []
        for k in range(int(6.0 / DT)):
            now = 100.0 + k * DT
            node._on_attitude(SimpleNamespace(name=["bank", "angle_of_attack"],
                                              position=[math.radians(30.0), math.radians(7.0)]))
            node._on_winch(SimpleNamespace(name=["winch"], position=[], velocity=[0.0],
                                           effort=[math.nan]))
            node.commands.attitude_time = node.commands.winch_time = now
            node._step(now)
            o = node.sim.observation
            banks.append(math.degrees(horizon_bank(o.attitude)))
            alphas.append(math.degrees(o.angle_of_attack))
        assert not node.commands.in_failsafe and not node.sim.crashed
        # the last two seconds: the bank and α held near their set points
        assert np.median(banks[-100:]) == pytest.approx(30.0, abs=5.0)
        assert np.median(alphas[-100:]) == pytest.approx(7.0, abs=1.5)
    finally:
        node.close()
        node.destroy_node()


def _turn_rates_by_side(azimuth, course):
    """The course's mean rate (rad/s) where the kite is left (azimuth > 10 deg) and right of
    the centre (< -10 deg)."""
    rate = np.diff(np.unwrap(course)) / DT
    az = np.degrees(azimuth[1:])
    return rate[az > 10.0].mean(), rate[az < -10.0].mean()


def test_a_scripted_assisted_stick_flies_figures_of_eight():
    """The stick script of a pilot: full roll one way for 3 s, centred for 2 s, full roll the
    other way for 3 s, centred for 2 s, and again; the fly-by-wire holds the bank and α."""
    scenario = load_scenario("fly")
    sim = Simulator(scenario.kite, environment=dataclasses.replace(scenario.environment),
                    tether=dataclasses.replace(scenario.tether, length=330.0),
                    initial=scenario.initial)
    fbw, stick = FlyByWire(kite=sim.kite), StickAttitude()

    def roll_stick(t):
        phase = t % 10.0
        return 0.0 if phase < 2.0 else 1.0 if phase < 5.0 else 0.0 if phase < 7.0 else -1.0

    azimuth, course, heights = [], [], []
    for k in range(int(60.0 / DT)):
        state = KiteState.from_observation(sim.observation)
        surfaces, loops = fbw.advance(state, stick.command(roll_stick(k * DT), 0.0), DT)
        fbw.commit(loops)
        o = sim.step(DT, dataclasses.replace(surfaces, winch_speed=0.0))
        azimuth.append(o.azimuth)
        course.append(o.course)
        heights.append(o.height)
        assert not sim.frozen, f"crashed at t = {o.time:.1f} s"
    azimuth, course = np.array(azimuth), np.array(course)
    crossings = np.count_nonzero(np.diff(np.sign(azimuth)))
    assert crossings >= 8                              # back and forth through the centre
    left, right = _turn_rates_by_side(azimuth, course)
    # a figure of eight turns one way on one side and the other way on the other
    assert left * right < 0 and min(abs(left), abs(right)) > 0.05
    assert min(heights) > 50.0
