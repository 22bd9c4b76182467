"""kite_sim and kite_autopilot as two ROS nodes (issue 9): in lockstep they fly the very flight
kite_run flies headless with the same scenario; the autopilot's phase arrives on autopilot/state."""
import os
import subprocess
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from processes import console_command as _console, stop  # noqa: E402
from kite_sim_ros.control.kite_state import KiteState  # noqa: E402
from kite_sim_ros.sim.runner import build  # noqa: E402
from kite_sim_ros.control.autopilot import Autopilot  # noqa: E402
from kite_sim_ros.sim.scenario import load_scenario  # noqa: E402

SCENARIO = "case3_reelout"
SECONDS = 10.0


def headless_positions(seconds):
    scenario = load_scenario(SCENARIO)
    sim, _ = build(scenario)
    autopilot = Autopilot(scenario.autopilot, kite=sim.kite)
    positions = {0: sim.observation.position.copy()}
    for k in range(1, int(round(seconds * scenario.rate_hz)) + 1):
        inputs = autopilot.step(KiteState.from_observation(sim.observation),
                                1.0 / scenario.rate_hz).inputs
        positions[k] = sim.step(1.0 / scenario.rate_hz, inputs).position.copy()
    return positions


def test_the_node_pair_in_lockstep_flies_the_headless_flight():
    domain = 140 + os.getpid() % 30
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    processes = [
        subprocess.Popen(_console("kite_sim", "kite_sim_ros.ros.sim_node") + [
            "--ros-args", "-p", f"scenario:={SCENARIO}", "-p", "time_mode:=lockstep",
            "-p", "lockstep.timeout:=300.0"], env=env, stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE, text=True)]
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("listener", context=context)
    # every flight the listener hears, a new one whenever the stamps go back (a reset): the pair
    # may fly before the reset below, and that flight's steps must not count for the one after
    flights, phases = [], []

    def on_odom(m):
        k = int(round((m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec) * 50))
        p = m.pose.pose.position
        if not flights or k <= max(flights[-1]):
            flights.append({})
        flights[-1][k] = np.array([p.x, p.y, p.z])
    node.create_subscription(Odometry, "/odom", on_odom, 100)
    node.create_subscription(String, "/autopilot/state", lambda m: phases.append(m.data), 100)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    expected = headless_positions(SECONDS)
    try:
        deadline = time.monotonic() + 120.0

        def wait_for(condition):
            while not condition() and time.monotonic() < deadline:
                for p in processes:
                    assert p.poll() is None, p.stderr.read()
                executor.spin_once(timeout_sec=0.05)
            assert condition()
        # kite_sim waits at t = 0 for an answer nobody gives yet; once the autopilot and this
        # listener are connected, a reset publishes t = 0 again and the pair starts
        wait_for(lambda: node.count_publishers("/odom") == 1)
        processes.append(subprocess.Popen(
            _console("kite_autopilot", "kite_sim_ros.ros.autopilot_node")
            + ["--ros-args", "-p", f"scenario:={SCENARIO}"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True))
        wait_for(lambda: node.count_subscribers("/odom") >= 2
                 and node.count_publishers("/controls/surfaces") >= 1)
        reset = node.create_client(Trigger, "/kite_sim/reset")
        wait_for(reset.service_is_ready)
        time.sleep(1.0)                         # let discovery settle between the two nodes
        before = len(flights)
        future = reset.call_async(Trigger.Request())
        wait_for(future.done)
        phases.clear()
        last = int(SECONDS * 50)
        wait_for(lambda: len(flights) > before and last in flights[-1])
        odom = flights[-1]
    finally:
        for p in processes:
            stop(p)
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    common = sorted(set(odom) & set(expected))
    assert len(common) > 0.95 * last           # best effort to the listener, but close to all
    deviation = max(np.linalg.norm(odom[k] - expected[k]) for k in common)
    # the same flight: what differs is roundoff (the attitude goes through a quaternion), which
    # the flight's own sensitivity grows to about a millimetre in 10 s
    assert deviation < 0.01, f"{deviation:.4f} m apart"
    assert set(phases) == {"power"}


def test_the_node_carries_its_gains_to_the_scenarios_kite_or_the_one_named():
    """kite_autopilot flies the gains kite_run flies: carried to the scenario's kite by default
    (control/handling.py), or to `-p kite:=NAME`."""
    from rclpy.parameter import Parameter
    from kite_sim_ros.control.handling import gains_for_kite
    from kite_sim_ros.ros.autopilot_node import KiteAutopilotNode
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=170 + os.getpid() % 30)
    tuned = load_scenario("pumping_cycles").autopilot.gains
    try:
        for extra, kite in (([], "ap2"), ([Parameter("kite", value="ap2_thesis")],
                                          "ap2_thesis")):
            node = KiteAutopilotNode(context=context, parameter_overrides=[
                Parameter("scenario", value="pumping_cycles"), *extra])
            try:
                assert node.autopilot.settings.gains == gains_for_kite(tuned, kite)
            finally:
                node.destroy_node()
        assert gains_for_kite(tuned, "ap2").bank_kp < 0.6 * tuned.bank_kp
    finally:
        rclpy.shutdown(context=context)


def test_below_cut_in_the_autopilot_node_parks_and_warns_once():
    # kite_sim in a wind below cut-in (5.2 m/s at the kite), the autopilot judging it over 1 s
    # instead of 60: it parks (autopilot/state) and says why on its log, once (lockstep: the
    # pair starts when kite_sim asks again and the autopilot hears it)
    domain = 170 + os.getpid() % 30
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    sim = subprocess.Popen(_console("kite_sim", "kite_sim_ros.ros.sim_node") + [
        "--ros-args", "-p", "scenario:=pumping_cycles", "-p", "environment.v_ref:=4.0",
        "-p", "time_mode:=lockstep", "-p", "lockstep.timeout:=300.0"], env=env,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    pilot = subprocess.Popen(_console("kite_autopilot", "kite_sim_ros.ros.autopilot_node") + [
        "--ros-args", "-p", "scenario:=pumping_cycles", "-p", "cut_out.averaging_time:=1.0"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("listener", context=context)
    phases = []
    node.create_subscription(String, "/autopilot/state", lambda m: phases.append(m.data), 100)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        deadline = time.monotonic() + 120.0
        parked = None                            # when the first park was heard
        while time.monotonic() < deadline and (parked is None or time.monotonic() < parked + 2):
            for p in (sim, pilot):
                assert p.poll() is None, p.stderr.read()
            executor.spin_once(timeout_sec=0.05)
            if parked is None and "park" in phases:
                parked = time.monotonic()        # and 2 s more of parking: warned once only
    finally:
        for p in (sim, pilot):
            stop(p)
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert parked is not None and phases[-1] == "park"
    log = pilot.stderr.read()
    assert log.count("cut out at") == 1 and "below cut-in" in log
