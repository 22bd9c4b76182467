"""kite_sim under ROS 2 (issue 6): topics and types, 50 Hz in realtime while recording, control
signs, refused commands counted, the failsafe, reset, and the bag matching what was seen."""
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from kite_sim_ros.io.messages import STATIC_TOPIC_TYPES, TOPIC_TYPES, absolute  # noqa: E402

DOMAIN = 20 + os.getpid() % 60     # each test below that starts its own nodes adds 60 or 120


def launch(*parameters, namespace="", domain=DOMAIN):
    """kite_sim in a subprocess of its own, in this test's ROS domain."""
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    exe = shutil.which("kite_sim", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.ros.sim_node"]
    args = ["--ros-args"] + [a for p in parameters for a in ("-p", p)]
    if namespace:
        args += ["-r", f"__ns:={namespace}"]
    return subprocess.Popen(cmd + args, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


class Harness:
    """The node under test in a subprocess, and a listener node in this process."""

    def __init__(self, *parameters, namespace="", domain=DOMAIN, listener_parameters=()):
        self.process = launch(*parameters, namespace=namespace, domain=domain)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("test_listener", context=self.context,
                                      parameter_overrides=list(listener_parameters))
        ns = namespace.rstrip("/")
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.odom, self.diagnostics = [], []
        self.node.create_subscription(Odometry, f"{ns}/odom", lambda m: self.odom.append((time.monotonic(), m)), qos)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, qos)
        command_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.surfaces = self.node.create_publisher(JointState, f"{ns}/controls/surfaces", command_qos)
        self.winch = self.node.create_publisher(JointState, f"{ns}/controls/winch", command_qos)
        self.reset = self.node.create_client(Trigger, f"{ns}/kite_sim/reset")
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def wait_for_odom(self, timeout=30.0):
        """Until the first odom: start-up (numba may compile) and discovery."""
        deadline = time.monotonic() + timeout
        while not self.odom and time.monotonic() < deadline and self.process.poll() is None:
            self.spin(0.2)
        assert self.odom, "no odom from kite_sim: " + (self.process.stderr.read() if self.process.poll() else "")

    def spin(self, seconds, every=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if every:
                every()
            self.executor.spin_once(timeout_sec=0.02)

    def command(self, aileron=0.0, surfaces_names=("aileron", "elevator", "rudder"), positions=None,
                stamp=None, winch=True):
        msg = JointState(name=list(surfaces_names),
                         position=positions if positions is not None else [aileron, 0.0, 0.0])
        if stamp is not None:
            msg.header.stamp = stamp
        self.surfaces.publish(msg)
        if winch:
            winch_msg = JointState(name=["winch"], velocity=[0.0], effort=[math.nan])
            if stamp is not None:
                winch_msg.header.stamp = stamp
            self.winch.publish(winch_msg)

    def diagnostic(self, key, node="/kite_sim"):
        statuses = [s for d in self.diagnostics for s in d.status if s.name.startswith(node + ":")]
        values = {kv.key: kv.value for kv in statuses[-1].values}
        return float(values[key]) if values[key] not in ("True", "False") else values[key] == "True"

    def close(self):
        if self.process.returncode is not None and self.context is None:
            return
        self.process.send_signal(signal.SIGINT)
        try:
            self.process.wait(timeout=20)
        finally:
            self.process.kill()
            if self.context is not None:
                self.executor.shutdown()
                self.node.destroy_node()
                rclpy.shutdown(context=self.context)
                self.context = None


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    bag = tmp_path_factory.mktemp("node") / "live"
    h = Harness("environment.v_ref:=35.0", f"record:={bag}")
    try:
        h.wait_for_odom()
        h.spin(1.0)
        yield h, bag
    finally:
        h.close()


def test_every_topic_is_there_with_its_type(harness):
    h, _ = harness
    topics = dict(h.node.get_topic_names_and_types())
    for topic, type_name in {**TOPIC_TYPES, **STATIC_TOPIC_TYPES}.items():
        assert topics.get(absolute(topic)) == [type_name], topic
    assert topics["/diagnostics"] == ["diagnostic_msgs/msg/DiagnosticArray"]


def _position(m):
    return (m.x, m.y, m.z)


def test_tf_carries_the_kite_and_the_static_frames(harness):
    from rclpy.qos import DurabilityPolicy
    from tf2_msgs.msg import TFMessage
    h, _ = harness
    dynamic, static = [], []
    h.node.create_subscription(TFMessage, "/tf", dynamic.append,
                               QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    # subscribed long after kite_sim published it: latched (transient local), it comes anyway
    h.node.create_subscription(TFMessage, "/tf_static", static.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    h.spin(1.0)
    assert static and [(t.header.frame_id, t.child_frame_id) for t in static[0].transforms] == \
        [("map", "winch")]
    odom = {(m.header.stamp.sec, m.header.stamp.nanosec): m for _, m in h.odom}
    matched = 0
    for message in dynamic:
        transform, = message.transforms
        assert (transform.header.frame_id, transform.child_frame_id) == ("map", "kite/base_link")
        m = odom.get((transform.header.stamp.sec, transform.header.stamp.nanosec))
        if m is not None:
            matched += 1
            assert _position(transform.transform.translation) == _position(m.pose.pose.position)
            assert _position(transform.transform.rotation) == _position(m.pose.pose.orientation)
    assert matched >= 40


def test_odom_arrives_at_50_hz_in_realtime_while_recording(harness):
    h, _ = harness
    start = len(h.odom)
    h.spin(20.0)
    received = h.odom[start:]
    rate = (len(received) - 1) / (received[-1][0] - received[0][0])
    assert rate == pytest.approx(50.0, abs=1.0)
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in received]
    assert all(b - a == pytest.approx(0.02, abs=1e-6) for a, b in zip(stamps, stamps[1:]))
    # lateness is measured against the node's own 50 Hz schedule: a typical second's worst is a
    # fraction of a period, under 1 ms on a quiet machine; an offset of the schedule's start
    # once showed up as 100 ms here. The bound sits between the two: a machine busy with other
    # work (a median of 22 ms was seen once, with the rate still 50 Hz) is not a fault of the node
    windows = [float(kv.value) for d in h.diagnostics[-15:] for kv in d.status[0].values
               if kv.key == "lateness_max_ms"]
    assert len(windows) >= 10 and sorted(windows)[len(windows) // 2] < 50.0


def test_positive_aileron_rolls_left(harness):
    h, _ = harness
    h.spin(1.0, every=lambda: h.command(0.0))
    start = len(h.odom)
    h.spin(0.5, every=lambda: h.command(0.1))
    # FLU roll rate = FRD p; +aileron rolls left: negative
    assert min(m.twist.twist.angular.x for _, m in h.odom[start:]) < -0.01


def test_garbage_commands_are_refused_counted_and_survived(harness):
    h, _ = harness
    h.spin(1.2)
    before = h.diagnostic("commands_refused")
    # commands are best effort with depth 1: space them so that none replaces another unread
    for names, bad in ((("aileron", "elevator", "rudder"), [math.nan, 0.0, 0.0]),
                       (("aileron", "elevator", "rudder"), [math.inf, 0.0, 0.0]),
                       (("flaps",), [0.1]), (("aileron", "rudder"), [0.1])):
        h.command(surfaces_names=names, positions=bad)
        h.spin(0.15)
    h.spin(1.5)
    assert h.process.poll() is None
    assert h.diagnostic("commands_refused") >= before + 4


def test_stale_commands_switch_to_the_failsafe(harness):
    h, _ = harness
    h.spin(1.2, every=lambda: h.command(0.05))
    h.spin(1.5)                                   # silence: older than command_timeout
    assert h.diagnostic("failsafe") is True and h.diagnostic("commands_stale") >= 1


def test_reset_restores_the_initial_state(harness):
    h, _ = harness
    assert h.reset.wait_for_service(timeout_sec=5.0)
    future = h.reset.call_async(Trigger.Request())
    h.executor.spin_until_future_complete(future, timeout_sec=5.0)
    assert future.result().success
    start = len(h.odom)
    h.spin(0.3)
    first = h.odom[start][1]
    assert first.header.stamp.sec == 0 and first.header.stamp.nanosec <= 40_000_000


def test_the_recorded_bag_holds_what_a_subscriber_saw_across_a_reset(harness):
    from foxglove import assert_foxglove_opens
    h, bag = harness
    seen = [_position(m.pose.pose.position) for _, m in h.odom]
    h.close()
    with AnyReader([bag]) as reader:
        odom = [c for c in reader.connections if c.topic == "/odom"]
        recorded, stamps = [], []
        for connection, t, raw in reader.messages(connections=odom):
            m = reader.deserialize(raw, connection.msgtype)
            recorded.append(_position(m.pose.pose.position))
            stamps.append((t, m.header.stamp.sec * 10**9 + m.header.stamp.nanosec))
    # the listener saw a run of what was recorded, in the same order, the reset included
    start = recorded.index(seen[0])
    assert recorded[start:start + len(seen)] == seen and len(seen) > 100
    assert recorded.count(recorded[0]) == 2           # the initial state, twice: the reset
    # in the bag the second flight goes on after the first: log times = stamps, increasing
    assert all(t == s for t, s in stamps) and all(a < b for (a, _), (b, _) in zip(stamps, stamps[1:]))
    for path in sorted(bag.glob("*.mcap")):
        assert_foxglove_opens(path)


def _seconds(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


def test_fast_mode_publishes_clock_that_drives_a_use_sim_time_timer():
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from std_srvs.srv import SetBool
    h = Harness("time_mode:=fast", "solver.name:=radau_iia", domain=DOMAIN + 60,
                listener_parameters=[Parameter("use_sim_time", Parameter.Type.BOOL, True)])

    def set_paused(value):
        pause = h.node.create_client(SetBool, "/kite_sim/pause")
        assert pause.wait_for_service(timeout_sec=5.0)
        future = pause.call_async(SetBool.Request(data=value))
        deadline = time.monotonic() + 10.0
        while not future.done() and time.monotonic() < deadline:
            h.spin(0.05)
        assert future.done() and future.result().success
    try:
        h.wait_for_odom()
        # measured past the start (the first steps may still load or compile numba's code)
        deadline = time.monotonic() + 120.0
        while _seconds(h.odom[-1][1].header.stamp) < 1.0 and time.monotonic() < deadline:
            h.spin(0.1)
        clock, ticks = [], []
        h.node.create_subscription(Clock, "/clock", lambda m: clock.append(_seconds(m.clock)),
                                   QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        h.node.create_timer(0.1, lambda: ticks.append(h.node.get_clock().now().nanoseconds * 1e-9))
        h.spin(4.0)
        simulated = clock[-1] - clock[0]
        # the clock steps by the node's 20 ms, and a sim-time timer ticks every 0.1 s of it.
        # rclpy's time source takes /clock best effort with a depth of 1, so a busy listener
        # misses clock steps: a tick comes a few steps late, or, when the clock jumps past a
        # whole period, not at all (291 ticks against 309 once, 169 against 173 another time)
        assert np.diff(clock) == pytest.approx(0.02, abs=1e-9)
        in_window = [t for t in ticks if clock[0] <= t <= clock[-1]]
        expected = simulated / 0.1
        assert 0.8 * expected <= len(in_window) <= expected + 1
        assert np.median(np.diff(in_window)) == pytest.approx(0.1, abs=1e-6)
        # what tells a timer on /clock from one on the wall at any speed of the machine (fast
        # mode runs 1-3x real time here, where the counts above cannot tell them apart):
        # paused, the clock stands still and the timer with it, where a wall timer ticks 10 Hz
        set_paused(True)
        h.spin(0.5)                       # what was in flight when the pause came
        held, ticks_held = len(clock), len(ticks)
        h.spin(2.0)
        assert len(clock) == held and len(ticks) == ticks_held
        set_paused(False)
        h.spin(1.0)
        assert len(ticks) > ticks_held and clock[-1] > clock[held - 1]
    finally:
        h.close()


@pytest.mark.parametrize("delay", [0.5, 2.0, 4.0])
def test_a_stop_during_start_up_ends_quietly(delay):
    """SIGTERM (a launcher's stop, a batch system's) may come while the model loads, before
    the node spins: wherever it lands, the node ends without a traceback, as a stop (0), or
    killed by the signal before Python's handlers are up."""
    process = launch(domain=DOMAIN + 70)
    time.sleep(delay)
    process.send_signal(signal.SIGTERM)
    try:
        process.wait(timeout=30)
    finally:
        process.kill()
    stderr = process.stderr.read()
    assert "Traceback" not in stderr, stderr
    assert process.returncode in (0, -signal.SIGTERM), (process.returncode, stderr)


def test_lockstep_advances_exactly_one_step_per_answer():
    h = Harness("time_mode:=lockstep", "lockstep.timeout:=30.0", domain=DOMAIN + 60)

    def steps():        # the distinct times published (it asks again while it waits)
        return sorted({_seconds(m.header.stamp) for _, m in h.odom})
    try:
        h.wait_for_odom()
        h.spin(1.0)
        assert steps() == [0.0] and len(h.odom) >= 3          # nobody answered: it waits, asking
        for k in range(10):
            now = h.odom[-1][1].header.stamp
            h.command(0.02, stamp=now, winch=False)
            h.spin(0.3)
            assert len(steps()) == k + 1                      # the winch has not answered yet
            h.command(0.02, stamp=now)
            h.spin(0.3)
            assert len(steps()) == k + 2
        times = steps()
        assert all(b - a == pytest.approx(0.02, abs=1e-9) for a, b in zip(times, times[1:]))
        h.command(0.02, stamp=h.odom[0][1].header.stamp)   # an answer to an old step: no step
        h.spin(0.5)
        assert steps() == times
    finally:
        h.close()


def test_two_kites_fly_side_by_side_in_two_namespaces():
    domain = DOMAIN + 120
    h = Harness("initial.azimuth_deg:=-20.0", namespace="/kite1", domain=domain)
    second = launch("initial.azimuth_deg:=20.0", namespace="/kite2", domain=domain)
    other = []
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    h.node.create_subscription(Odometry, "/kite2/odom", other.append, qos)
    def reported(node):
        return any(s.name.startswith(node + ":") for d in h.diagnostics for s in d.status)

    try:
        h.wait_for_odom()
        # the second process starts on its own time (a busy machine: seconds later); each node
        # reports its diagnostics once a second once it flies
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (
                other and reported("/kite1/kite_sim") and reported("/kite2/kite_sim")
                and h.diagnostic("sim_time", node="/kite2/kite_sim") > 1.0):
            h.spin(0.5)
        assert other, "no odom from /kite2"
        # azimuth is measured from the wind (x) towards y: the two kites sit on opposite sides
        assert h.odom[-1][1].pose.pose.position.y * other[-1].pose.pose.position.y < 0
        # each names its frames after its namespace
        assert h.odom[-1][1].child_frame_id == "kite1/kite/base_link"
        assert other[-1].child_frame_id == "kite2/kite/base_link"
        assert h.diagnostic("sim_time", node="/kite1/kite_sim") > 1.0
        assert h.diagnostic("sim_time", node="/kite2/kite_sim") > 1.0
        services = dict(h.node.get_service_names_and_types())
        assert {"/kite1/kite_sim/reset", "/kite2/kite_sim/reset"} <= set(services)
    finally:
        second.send_signal(signal.SIGINT)
        try:
            second.wait(timeout=20)
        finally:
            second.kill()
            h.close()
