"""kite_sim under ROS 2 (issue 6): topics and types, 50 Hz in realtime while recording, control
signs, refused commands counted, the failsafe, reset, and the bag matching what was seen."""
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

rclpy = pytest.importorskip("rclpy")
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from kite_sim_ros.io.messages import TOPIC_TYPES  # noqa: E402

DOMAIN = 100 + os.getpid() % 50


class Harness:
    """The node under test in a subprocess, and a listener node in this process."""

    def __init__(self, bag):
        env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        exe = shutil.which("kite_sim", path=os.path.dirname(sys.executable))
        cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.ros.sim_node"]
        self.process = subprocess.Popen(
            cmd + ["--ros-args", "-p", "environment.v_ref:=35.0", "-p", f"record:={bag}"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=DOMAIN)
        self.node = rclpy.create_node("test_listener", context=self.context)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.odom, self.diagnostics = [], []
        self.node.create_subscription(Odometry, "/odom", lambda m: self.odom.append((time.monotonic(), m)), qos)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, qos)
        command_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.surfaces = self.node.create_publisher(JointState, "/controls/surfaces", command_qos)
        self.winch = self.node.create_publisher(JointState, "/controls/winch", command_qos)
        self.reset = self.node.create_client(Trigger, "/kite_sim/reset")
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, seconds, every=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if every:
                every()
            self.executor.spin_once(timeout_sec=0.02)

    def command(self, aileron=0.0, surfaces_names=("aileron", "elevator", "rudder"), positions=None):
        msg = JointState(name=list(surfaces_names),
                         position=positions if positions is not None else [aileron, 0.0, 0.0])
        self.surfaces.publish(msg)
        self.winch.publish(JointState(name=["winch"], velocity=[0.0], effort=[math.nan]))

    def diagnostic(self, key):
        values = {kv.key: kv.value for kv in self.diagnostics[-1].status[0].values}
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
    h = Harness(bag)
    try:
        deadline = time.monotonic() + 30.0         # start-up (numba may compile) and discovery
        while not h.odom and time.monotonic() < deadline and h.process.poll() is None:
            h.spin(0.2)
        assert h.odom, "no odom from kite_sim: " + (h.process.stderr.read() if h.process.poll() else "")
        h.spin(1.0)
        yield h, bag
    finally:
        h.close()


def test_every_topic_is_there_with_its_type(harness):
    h, _ = harness
    topics = dict(h.node.get_topic_names_and_types())
    for topic, type_name in TOPIC_TYPES.items():
        assert topics.get(f"/{topic}") == [type_name], topic
    assert topics["/diagnostics"] == ["diagnostic_msgs/msg/DiagnosticArray"]


def test_odom_arrives_at_50_hz_in_realtime_while_recording(harness):
    h, _ = harness
    start = len(h.odom)
    h.spin(20.0)
    received = h.odom[start:]
    rate = (len(received) - 1) / (received[-1][0] - received[0][0])
    assert rate == pytest.approx(50.0, abs=1.0)
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in received]
    assert all(b - a == pytest.approx(0.02, abs=1e-6) for a, b in zip(stamps, stamps[1:]))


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


def test_the_recorded_bag_holds_what_a_subscriber_saw(harness):
    h, bag = harness
    seen = {(m.header.stamp.sec, m.header.stamp.nanosec): m.pose.pose.position.z for _, m in h.odom}
    h.close()
    with AnyReader([bag]) as reader:
        odom = [c for c in reader.connections if c.topic == "/odom"]
        recorded = {}
        for connection, _, raw in reader.messages(connections=odom):
            m = reader.deserialize(raw, connection.msgtype)
            recorded[(m.header.stamp.sec, m.header.stamp.nanosec)] = m.pose.pose.position.z
    # a reset starts the stamps again, so compare the last run of stamps the listener saw
    common = set(seen) & set(recorded)
    assert len(common) > 100
    assert all(seen[k] == recorded[k] for k in common if list(seen).count(k) == 1)
