"""kite_teleop: sensor_msgs/Joy (from the joy node or kite_joy) → controls/surfaces and
controls/winch, mapped as control/teleop.py says, with buttons for the sim's reset and pause.
When Joy messages stop it publishes neutral once and stays quiet, so kite_sim's failsafe takes
over; while the enable button is required and released it stays quiet too."""
from __future__ import annotations

import math
import sys
import time

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Joy, JointState
from std_srvs.srv import SetBool, Trigger

from ..control.teleop import SURFACES, Teleop, TeleopOutput, TeleopSettings
from ..control.winch_controller import WinchController
from ..io.kite_files import load_kite
from ..io.winch_control_file import load_winch_control
from .params import declare_settings
from .spin import spin_node


def winch_message(speed: float | None, force: float | None, stamp) -> JointState:
    """controls/winch: velocity = speed set point or effort = force set point, the other NaN."""
    winch = JointState(name=["winch"], velocity=[math.nan if speed is None else speed],
                       effort=[math.nan if force is None else force])
    winch.header.stamp = stamp
    return winch


def command_messages(output: TeleopOutput, stamp):
    """The two JointState commands of a teleop output (DESIGN.md §2); the winch's is None when
    the output sets no winch set point (the winch controller's mode sets it apart)."""
    surfaces = JointState(name=list(SURFACES), position=[output.surfaces[n] for n in SURFACES])
    surfaces.header.stamp = stamp
    if output.winch_speed is None and output.winch_force is None:
        return surfaces, None
    return surfaces, winch_message(output.winch_speed, output.winch_force, stamp)


class CommandPublisher:
    """controls/surfaces and controls/winch of one node, best effort as kite_sim takes them."""

    def __init__(self, node: Node):
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.node = node
        self.surfaces = node.create_publisher(JointState, "controls/surfaces", qos)
        self.winch = node.create_publisher(JointState, "controls/winch", qos)

    def publish(self, output: TeleopOutput) -> None:
        surfaces, winch = command_messages(output, self.node.get_clock().now().to_msg())
        self.surfaces.publish(surfaces)
        if winch is not None:
            self.winch.publish(winch)

    def publish_winch_speed(self, speed: float) -> None:
        self.winch.publish(winch_message(speed, None, self.node.get_clock().now().to_msg()))


class SimServices:
    """kite_sim's ~/reset and ~/pause, called without waiting (a teleop never blocks)."""

    def __init__(self, node: Node, sim_node: str):
        self.node = node
        self.reset_client = node.create_client(Trigger, f"{sim_node}/reset")
        self.pause_client = node.create_client(SetBool, f"{sim_node}/pause")
        self.paused = False

    def _call(self, client, request) -> bool:
        if not client.service_is_ready():
            self.node.get_logger().warning(f"{client.srv_name} is not available",
                                           throttle_duration_sec=2.0)
            return False
        client.call_async(request)
        return True

    def reset(self) -> None:
        self._call(self.reset_client, Trigger.Request())

    def toggle_pause(self) -> None:
        if self._call(self.pause_client, SetBool.Request(data=not self.paused)):
            self.paused = not self.paused


class KiteTeleopNode(Node):
    def __init__(self, **node_options):
        super().__init__("kite_teleop", **node_options)
        self.declare_parameter("kite", "ap2")
        self.declare_parameter("sim_node", "kite_sim")
        settings = declare_settings(self, TeleopSettings)
        kite = load_kite(self.get_parameter("kite").value, check_tables=False)
        limits = [math.radians(getattr(kite, s).control.max_deflection_deg) for s in ("wing", "ht", "vt")]
        self.teleop = Teleop(settings, limits)
        self.commands = CommandPublisher(self)
        self.sim_services = SimServices(self, self.get_parameter("sim_node").value)
        self.last_joy = None              # monotonic time of the last Joy; None: silent
        # controller mode: the winch controller runs on each winch/state, f_high from the stick
        self.winch_controller = WinchController(load_winch_control())
        self.winch_limit = None
        self.winch_engaged = False
        self.create_subscription(Joy, "joy", self._on_joy, 10)
        self.create_subscription(JointState, "winch/state", self._on_winch_state, 10)
        self.create_timer(0.05, self._watch_silence)
        self.get_logger().info(f"flying {kite.name}: {settings.axis}, winch {self.teleop.winch_mode}")

    def _on_joy(self, msg: Joy):
        axes, buttons = list(msg.axes), list(msg.buttons)
        output = self.teleop.calc_output(axes, buttons)
        self.teleop.update(axes, buttons)
        self.last_joy = time.monotonic()
        if output.surfaces is not None:
            self.commands.publish(output)
        controlling = self.teleop.winch_mode == "controller" and output.surfaces is not None
        self.winch_limit = output.winch_limit if controlling else None
        for action in output.actions:
            if action == "reset":
                self.sim_services.reset()
            elif action == "pause":
                self.sim_services.toggle_pause()
            else:
                self.get_logger().info(f"winch mode: {self.teleop.winch_mode}")

    def _on_winch_state(self, msg: JointState):
        if self.winch_limit is None or not (msg.velocity and msg.effort):
            self.winch_engaged = False
            return
        force, speed = msg.effort[0], msg.velocity[0]
        if not (math.isfinite(force) and math.isfinite(speed)):
            return
        if not self.winch_engaged:                   # it takes over from the drum's speed
            self.winch_controller.reset(speed)
            self.winch_engaged = True
        v_set = self.winch_controller.calc_output(force, speed, f_high=self.winch_limit)
        self.winch_controller.update(force, speed, f_high=self.winch_limit)
        self.commands.publish_winch_speed(v_set)

    def _watch_silence(self):
        if self.last_joy is not None and time.monotonic() - self.last_joy > self.teleop.settings.joy_timeout:
            self.get_logger().warning("no Joy messages: neutral, then the sim's failsafe")
            self.commands.publish(TeleopOutput(dict.fromkeys(SURFACES, 0.0), 0.0, None))
            self.last_joy = None
            self.winch_limit = None


def main(argv=None) -> int:
    return spin_node("kite_teleop", KiteTeleopNode, argv)


if __name__ == "__main__":
    sys.exit(main())
