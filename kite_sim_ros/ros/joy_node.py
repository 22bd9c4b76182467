"""kite_joy: a joystick from /dev/input (evdev) → sensor_msgs/Joy on `joy`, as the ROS joy node
publishes it (io/joy_emulation.py), since that package is not installable here.

    kite_joy [--list] [--echo] [--record FILE | --replay FILE]
             [--ros-args -p device:=PATH_OR_NAME -p deadzone:=0.05 -p autorepeat_rate:=20.0]

--list shows the joysticks found; --echo prints each message; --record also writes the raw events
to a capture, --replay publishes a capture instead of a device (in real time, once a subscriber
is there or after 5 s)."""
from __future__ import annotations

import argparse
import os
import select
import sys
import threading
import time

import rclpy
from rclpy.node import Node
from sensor_msgs.msg import Joy

from ..io.evdev import (EVENT, EVENT_GLOB, axis_values, decode, encode, find_joysticks,
                        read_capture, write_capture_header, EV_ABS)
from ..io.joy_emulation import JoyEmulator

NOT_FOUND = ("no joystick found: looked for evdev devices {glob} with an absolute X axis and a "
             "joystick or gamepad button{why}. Is it plugged in, and may this user read "
             "/dev/input (the 'input' group)?")


def choose_device(wanted: str, pattern: str = EVENT_GLOB):
    """(path, layout) of the joystick `wanted` names (a path, part of a name, or "" for the first);
    LookupError with what was looked for."""
    found = find_joysticks(pattern)
    if wanted:
        found = [(p, lay) for p, lay in found if p == wanted or wanted.lower() in lay.name.lower()]
    if not found:
        folder = os.path.dirname(pattern)
        why = (f" ({folder} does not exist)" if not os.path.isdir(folder)
               else f" matching {wanted!r}" if wanted else "")
        raise LookupError(NOT_FOUND.format(glob=pattern, why=why))
    return found[0]


class KiteJoyNode(Node):
    def __init__(self, echo: bool = False, **node_options):
        super().__init__("kite_joy", **node_options)
        self.device = self.declare_parameter("device", "").value
        self.deadzone = self.declare_parameter("deadzone", 0.05).value
        self.autorepeat_rate = self.declare_parameter("autorepeat_rate", 20.0).value
        self.publisher = self.create_publisher(Joy, "joy", 10)
        self.echo = echo

    def emulator(self, layout, start):
        return JoyEmulator(layout, self.deadzone, self.autorepeat_rate, start)

    def publish_state(self, axes, buttons):
        msg = Joy(axes=axes, buttons=buttons)
        msg.header.frame_id = "joy"
        msg.header.stamp = self.get_clock().now().to_msg()
        self.publisher.publish(msg)
        if self.echo:
            print("axes " + " ".join(f"{a:+.3f}" for a in axes) + "  buttons "
                  + "".join(str(b) for b in buttons), flush=True)

    def read_device(self, path, layout, capture, stop: threading.Event):
        """joy_node's loop on an evdev device: wait for events up to the repeat interval."""
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        try:
            joy = self.emulator(layout, time.monotonic())
            for code, value in axis_values(fd, layout):          # the state before any event
                joy.event(time.monotonic(), EV_ABS, code, value)
                if capture:
                    capture.write(encode(0.0, EV_ABS, code, value))
            start = time.monotonic()
            while not stop.is_set():
                ready, _, _ = select.select([fd], [], [], joy.interval_ms / 1000.0)
                if not ready:
                    if joy.wake(time.monotonic()):
                        self.publish_state(*joy.state())
                    continue
                try:
                    data = os.read(fd, EVENT.size * 64)
                except BlockingIOError:
                    continue
                if capture:        # the device's clock is not ours: store times since start
                    now = time.monotonic() - start
                    for _, kind, code, value in decode(data):
                        capture.write(encode(now, kind, code, value))
                for _, kind, code, value in decode(data):
                    if joy.event(time.monotonic(), kind, code, value):
                        self.publish_state(*joy.state())
        except OSError as e:
            self.get_logger().error(f"{path}: {e} (unplugged?)")
        finally:
            os.close(fd)
            if capture:
                capture.close()

    def replay(self, path, stop: threading.Event, wait_for_subscriber: float = 5.0):
        """Publish a capture's messages at their times, once someone listens (or after
        wait_for_subscriber seconds), so that a replay is not lost to discovery."""
        layout, events = read_capture(path)
        published = self.emulator(layout, 0.0).replay(events)
        deadline = time.monotonic() + wait_for_subscriber
        while self.publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            if stop.wait(0.05):
                return
        start = time.monotonic()
        for t, axes, buttons in published:
            if stop.wait(max(0.0, t - (time.monotonic() - start))):
                return
            self.publish_state(axes, buttons)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="kite_joy", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--list", action="store_true", help="list the joysticks found and exit")
    parser.add_argument("--echo", action="store_true", help="print each Joy message")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--record", metavar="FILE", help="also write the raw events to FILE")
    source.add_argument("--replay", metavar="FILE", help="publish a capture instead of a device")
    args, ros_args = parser.parse_known_args(argv if argv is not None else sys.argv[1:])
    if args.list:
        found = find_joysticks()
        for path, layout in found:
            print(f"{path}: {layout.name}: {len(layout.axes)} axes, {len(layout.hats)} hats, "
                  f"{len(layout.buttons)} buttons")
        if not found:
            print(NOT_FOUND.format(glob=EVENT_GLOB, why=""))
        return 0
    rclpy.init(args=["kite_joy"] + ros_args)
    node = KiteJoyNode(echo=args.echo)
    stop = threading.Event()
    try:
        if args.replay:
            worker = threading.Thread(target=node.replay, args=(args.replay, stop), daemon=True)
            read_capture(args.replay)          # a malformed file fails here, with its name
        else:
            path, layout = choose_device(node.device)
            capture = open(args.record, "wb") if args.record else None
            if capture:
                write_capture_header(capture, layout)
            node.get_logger().info(f"{path}: {layout.name}")
            worker = threading.Thread(target=node.read_device, args=(path, layout, capture, stop),
                                      daemon=True)
    except (LookupError, ValueError, OSError) as e:
        print(f"kite_joy: {e}", file=sys.stderr)
        node.destroy_node()
        rclpy.try_shutdown()
        return 1
    worker.start()
    try:
        while worker.is_alive():
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        stop.set()
        worker.join(timeout=1.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
