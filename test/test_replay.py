"""kite_replay: a subscriber receives /clock and odom in order, with the bag's stamps, at the rate."""
import os
import shutil
import subprocess
import sys
import time

import pytest

rclpy = pytest.importorskip("rclpy")
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from kite_sim_ros.io.recorder import BagRecorder  # noqa: E402
from kite_sim_ros.model.atmosphere import Environment  # noqa: E402
from kite_sim_ros.sim.simulator import Simulator  # noqa: E402
from kite_sim_ros.sim.solvers import SolverSettings  # noqa: E402

DOMAIN = 40 + os.getpid() % 50          # a domain of its own, so parallel runs do not mix


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=35.0),
                    solver=SolverSettings(name="radau5ode"))
    folder = tmp_path_factory.mktemp("bags") / "replay"
    stamps = [0.0]
    with BagRecorder(folder) as recorder:
        recorder.write_observation(sim.observation)
        for _ in range(100):                                      # 2 s of flight
            o = sim.step(0.02)
            recorder.write_observation(o)
            stamps.append(o.time)
    return folder, stamps


def test_replay_publishes_clock_and_odom_in_order_at_the_rate(bag):
    folder, stamps = bag
    env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    node = rclpy.create_node("replay_listener", context=context)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    clocks, odoms = [], []
    node.create_subscription(Clock, "/clock", lambda m: clocks.append(
        m.clock.sec + m.clock.nanosec * 1e-9), qos)
    node.create_subscription(Odometry, "/odom", lambda m: odoms.append(
        (time.monotonic(), m.header.stamp.sec + m.header.stamp.nanosec * 1e-9)), qos)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    exe = shutil.which("kite_replay", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.ros.replay"]
    # the subscription must have matched before the replay plays: a reliable, volatile
    # publisher keeps nothing for a late joiner. On a busy 2-core machine discovery once took
    # just over 3 s (the first 12 odoms lost, a clean clone's `make test`): 6 s of delay
    replay = subprocess.Popen(cmd + [str(folder), "--rate", "2", "--delay", "6"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        while replay.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        drained = time.monotonic() + 1.0                      # what is still queued here
        while time.monotonic() < drained:
            executor.spin_once(timeout_sec=0.02)
    finally:
        replay.kill()
        _, err = replay.communicate()
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert [s for _, s in odoms] == pytest.approx(stamps, abs=1e-9), err
    assert clocks == sorted(clocks) and clocks[0] == pytest.approx(0.0) and clocks[-1] == pytest.approx(2.0)
    wall = odoms[-1][0] - odoms[0][0]
    assert wall == pytest.approx(2.0 / 2, rel=0.25)              # 2 s of flight at rate 2


def test_replay_refuses_what_is_not_a_bag(tmp_path):
    exe = shutil.which("kite_replay", path=os.path.dirname(sys.executable))
    cmd = [exe] if exe else [sys.executable, "-m", "kite_sim_ros.ros.replay"]
    result = subprocess.run(cmd + [str(tmp_path / "nothing")], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "cannot read" in result.stderr


def test_a_type_name_read_from_a_bag_imports_only_an_installed_message_type():
    from kite_sim_ros.ros.convert import message_class
    assert message_class("nav_msgs/msg/Odometry").__name__ == "Odometry"
    for crafted in ("os/msg/system", "subprocess/msg/Popen", "nav_msgs/msg/Odometry; import os",
                    "../../etc/msg/Passwd", "std_msgs/srv/Empty"):
        with pytest.raises(ValueError):
            message_class(crafted)
