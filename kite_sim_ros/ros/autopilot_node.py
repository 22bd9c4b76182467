"""kite_autopilot: flies kite_sim by itself (control/autopilot.py). It answers every odom
message, as soon as the wind and winch state of the same step are there (matched by stamp), with
controls/surfaces and controls/winch stamped like that odom, and publishes its phase on
autopilot/state. So it runs in realtime, in fast mode (it answers what it can), and in lockstep
(kite_sim then waits for each answer: the same flight as kite_run's headless autopilot).

    kite_autopilot --ros-args [-p scenario:=pumping_cycles | -p config:=FILE] [-p cycle.enabled:=true ...]

Every autopilot setting is a parameter (docs/settings.md), its default the scenario's autopilot,
else the settings file's (a YAML of AutopilotSettings keys), else the shipped one.

Services: ~/start (the power phase), ~/park (the holding pattern), ~/stop (stop commanding:
neutral once, then kite_sim's failsafe)."""
from __future__ import annotations


import numpy as np
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

from ..control.autopilot import Autopilot, AutopilotSettings
from ..control.kite_state import KiteState
from ..control.commands import Inputs
from ..io.autopilot_file import load_autopilot
from ..io.messages import AUTOPILOT_TOPICS, STRING, autopilot_messages
from ..io.schema import ConfigError
from ..model.observables import air_relative_angles
from ..sim.scenario import load_scenario
from .command_publisher import CommandPublisher
from .params import declare_settings
from .spin import spin_node

FLU = np.array([1.0, -1.0, -1.0])
SYNCED = ("odom", "wind", "winch")


def kite_state(odom, wind, winch) -> KiteState:
    """The KiteState of one step from kite_sim's messages (the inverse of io/messages.py)."""
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    flu = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    attitude = flu * FLU                          # FRD columns: y and z flipped
    lin, ang = odom.twist.twist.linear, odom.twist.twist.angular
    velocity = attitude @ (np.array([lin.x, lin.y, lin.z]) * FLU)
    wind_vector = np.array([wind.vector.x, wind.vector.y, wind.vector.z])
    airspeed, alpha, beta = air_relative_angles(wind_vector - velocity, attitude)
    stamp = odom.header.stamp
    return KiteState(stamp.sec + 1e-9 * stamp.nanosec, np.array([p.x, p.y, p.z]), velocity,
                     attitude, np.array([ang.x, ang.y, ang.z]) * FLU, airspeed, alpha, beta,
                     winch.effort[0], winch.position[0], winch.velocity[0])


class StampSync:
    """The messages of one step from several topics, matched by header stamp. The first topic
    leads: its message of a step drops what is pending for later stamps, which after a reset of
    the simulation can only be messages from before it."""

    def __init__(self, topics, keep: int = 10):
        self.topics, self.keep = tuple(topics), keep
        self.pending: dict = {}

    def add(self, topic, msg):
        """Returns {topic: msg} once every topic has a message of this stamp, else None."""
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if topic == self.topics[0]:
            for later in [k for k in self.pending if k > key]:
                del self.pending[later]
        step = self.pending.setdefault(key, {})
        step[topic] = msg
        if len(step) < len(self.topics):
            while len(self.pending) > self.keep:          # steps that never completed
                self.pending.pop(min(self.pending))
            return None
        for older in [k for k in self.pending if k <= key]:
            del self.pending[older]
        return step


class KiteAutopilotNode(Node):
    def __init__(self, **node_options):
        super().__init__("kite_autopilot", **node_options)
        config = self.declare_parameter("config", "").value
        scenario = self.declare_parameter("scenario", "").value
        self.rate_hz = self.declare_parameter("rate_hz", 50.0).value
        flown = load_scenario(scenario) if scenario else None
        base = flown.autopilot if flown else load_autopilot(config or None)
        if base is None:
            raise ConfigError(f"scenario {scenario}", "autopilot", "the scenario has no autopilot")
        # the kite it flies: the inner loops' gains are carried to it (control/handling.py)
        kite = self.declare_parameter("kite", flown.kite if flown else "ap2").value
        # every setting a parameter, its default the scenario's (or the file's, or the shipped)
        settings = declare_settings(self, AutopilotSettings, base)
        self.autopilot = Autopilot(settings, kite=kite)
        self.active = True
        self.commands = CommandPublisher(self)
        # the phase, and the winch controller's mode and limits (the force band of the cycle
        # statistics), as kite_run records them
        self.state_types = {topic: String if kind == STRING else Float64
                            for topic, kind in AUTOPILOT_TOPICS.items()}
        self.state_pubs = {topic: self.create_publisher(kind, topic, 10)
                           for topic, kind in self.state_types.items()}
        self.sync = StampSync(SYNCED)
        self.last_time = None
        self.last_answer = None
        self.cut_out_reported = False       # the supervisor's cut-out, warned about once
        self.create_subscription(Odometry, "odom", lambda m: self._on("odom", m), 10)
        self.create_subscription(Vector3Stamped, "wind", lambda m: self._on("wind", m), 10)
        self.create_subscription(JointState, "winch/state", lambda m: self._on("winch", m), 10)
        self.create_service(Trigger, "~/start", lambda rq, rs: self._request(rs, "power"))
        self.create_service(Trigger, "~/park", lambda rq, rs: self._request(rs, "park"))
        self.create_service(Trigger, "~/stop", self._on_stop)
        self.get_logger().info(f"autopilot ready: starts in {self.autopilot.phase}"
                               + (f", cycles {settings.cycle.min_length:g}-{settings.cycle.max_length:g} m"
                                  if settings.cycle.enabled else ""))

    def _on(self, topic, msg):
        step = self.sync.add(topic, msg)
        if step is None or not self.active:
            return
        winch = step["winch"]
        if not (winch.position and winch.velocity and winch.effort):
            return
        state = kite_state(step["odom"], step["wind"], winch)
        if self.last_time is not None and state.time == self.last_time and self.last_answer:
            self.commands.republish(self.last_answer)   # asked again (lockstep): the same answer
            return
        if self.last_time is not None and state.time < self.last_time:
            self.autopilot = Autopilot(self.autopilot.settings, kite=self.autopilot.kite)  # reset
            self.last_time, self.cut_out_reported = None, False
        # the step of the messages; before the second one, the node's nominal rate
        dt = (state.time - self.last_time) if self.last_time is not None else 1.0 / self.rate_hz
        if not 0.0 < dt < 1.0:                          # a pause: go on at the nominal step
            dt = 1.0 / self.rate_hz
        self.last_time = state.time
        out = self.autopilot.step(state, dt)
        if out.cut_out and not self.cut_out_reported:
            self.cut_out_reported = True
            self.get_logger().warning(f"cut out at {state.time:.1f} s: {out.cut_out}; parking "
                                      f"(~/start flies the cycle again)")
        self.last_answer = self.commands.publish(out.inputs, step["odom"].header.stamp)
        for topic, message in autopilot_messages(out).items():
            self.state_pubs[topic].publish(self.state_types[topic](data=message["data"]))

    def _request(self, response, phase):
        self.autopilot.request(phase)
        self.cut_out_reported = False
        self.active = True
        response.success, response.message = True, f"switching to {phase}"
        return response

    def _on_stop(self, request, response):
        self.active = False
        self.commands.publish(Inputs())
        response.success, response.message = True, "stopped: kite_sim's failsafe takes over"
        return response


def main(argv=None) -> int:
    return spin_node("kite_autopilot", KiteAutopilotNode, argv)


if __name__ == "__main__":
    import sys
    sys.exit(main())
