"""kite_joy (issue 7): an evdev event stream of a Logitech Extreme 3D Pro becomes the Joy
messages the ROS joy node publishes (axis order and signs, deadzone, hats, buttons, autorepeat),
and with no device it says what it looked for."""
import os
import subprocess
import time

import pytest

from kite_sim_ros.io.evdev import (ABS_HAT0X, ABS_X, BTN_JOYSTICK, BTN_MISC, EV_ABS, EV_KEY,
                                   EV_SYN, JoystickLayout, encode, read_capture,
                                   write_capture_header)
from kite_sim_ros.io.joy_emulation import JoyEmulator
from processes import console_command as _console

ABS_Y, ABS_RZ, ABS_THROTTLE, ABS_HAT0Y = 0x01, 0x05, 0x06, 0x11
BTN_TRIGGER, BTN_THUMB = BTN_JOYSTICK, BTN_JOYSTICK + 1
# as the kernel reports the Extreme 3D Pro: 10-bit stick, 8-bit twist and throttle, one hat,
# 12 buttons from BTN_TRIGGER
EXTREME_3D = JoystickLayout.from_capabilities(
    "Logitech Logitech Extreme 3D",
    {ABS_X: (0, 1023), ABS_Y: (0, 1023), ABS_RZ: (0, 255), ABS_THROTTLE: (0, 255),
     ABS_HAT0X: (-1, 1), ABS_HAT0Y: (-1, 1)},
    [BTN_JOYSTICK + k for k in range(12)])


def flight():
    """A short session: centre, full right, full forward, trigger, hat left, throttle forward."""
    events = []

    def at(t, *changes):
        events.extend((t, kind, code, value) for kind, code, value in changes)
        events.append((t, EV_SYN, 0, 0))
    at(0.000, (EV_ABS, ABS_X, 512), (EV_ABS, ABS_Y, 512), (EV_ABS, ABS_RZ, 128), (EV_ABS, ABS_THROTTLE, 128))
    at(0.400, (EV_ABS, ABS_X, 1023))                       # stick full right
    at(0.500, (EV_ABS, ABS_X, 512), (EV_ABS, ABS_Y, 0))    # centre, and full forward
    at(0.600, (EV_KEY, BTN_TRIGGER, 1))
    at(0.650, (EV_KEY, BTN_TRIGGER, 2))                    # the kernel's key repeat: no change
    at(0.700, (EV_KEY, BTN_TRIGGER, 0))
    at(0.800, (EV_ABS, ABS_HAT0X, -1))                     # hat left
    at(0.900, (EV_ABS, ABS_HAT0X, 0))
    at(1.000, (EV_ABS, ABS_THROTTLE, 0), (EV_ABS, ABS_RZ, 255))   # slider forward, twist right
    at(1.010, (EV_ABS, ABS_RZ, 255))                       # the same value again: nothing new
    return events


def test_the_layout_is_in_sdl_order_sticks_then_hats_buttons_from_btn_joystick():
    assert [a.code for a in EXTREME_3D.axes] == [ABS_X, ABS_Y, ABS_RZ, ABS_THROTTLE]
    assert EXTREME_3D.hats == (0,) and len(EXTREME_3D.buttons) == 12
    odd = JoystickLayout.from_capabilities("x", {ABS_X: (0, 1)}, [BTN_MISC + 1, BTN_TRIGGER])
    assert odd.buttons == (BTN_TRIGGER, BTN_MISC + 1)


def test_axis_scaling_signs_and_deadzone_are_the_joy_nodes():
    joy = JoyEmulator(EXTREME_3D, deadzone=0.05)
    value = lambda code, raw: joy.ros_value(joy.sdl_value(code, raw))  # noqa: E731
    assert value(ABS_X, 1023) == -1.0 and value(ABS_X, 0) == 1.0       # right negative, left positive
    assert value(ABS_Y, 0) == 1.0                                      # forward positive
    assert value(ABS_X, 512) == 0.0 and value(ABS_X, 535) == 0.0       # inside the deadzone
    # just outside it the output starts from zero (a smooth deadzone) and is linear beyond
    sdl = joy.sdl_value(ABS_X, 300)
    assert sdl < 0 and value(ABS_X, 300) == pytest.approx(-(sdl + 0.05 * 32767) / (0.95 * 32767))
    assert abs(value(ABS_X, 540)) < 0.01


def test_a_recorded_event_stream_gives_the_joy_nodes_messages(tmp_path):
    capture = tmp_path / "extreme3d.evdev"
    with open(capture, "wb") as f:
        write_capture_header(f, EXTREME_3D)
        for event in flight():
            f.write(encode(*event))
    layout, events = read_capture(capture)
    assert layout == EXTREME_3D and len(events) == len(flight())
    published = JoyEmulator(layout, deadzone=0.05, autorepeat_rate=20.0).replay(events, until=2.0)
    at = lambda t: [m for m in published if m[0] == pytest.approx(t)]  # noqa: E731

    assert all(len(axes) == 6 and len(buttons) == 12 for _, axes, buttons in published)
    assert at(0.4)[-1][1][0] == -1.0                       # full right
    forward = at(0.5)[-1][1]
    assert forward[0] == 0.0 and forward[1] == 1.0
    assert [m[2][0] for m in at(0.6)] == [1] and at(0.7)[-1][2][0] == 0
    held = [m for m in published if 0.6 <= m[0] < 0.7]     # the kernel's key repeat changes nothing
    assert all(m[2][0] == 1 for m in held)
    assert at(0.8)[-1][1][4] == 1.0 and at(0.9)[-1][1][4] == 0.0   # hat left is +1
    last = at(1.0)[-1][1]
    assert last[3] == 1.0 and last[2] == -1.0              # slider forward +, twist right -
    assert at(1.01) == []
    # nothing happens after 1.0 s: the state again every 50 ms (autorepeat 20 Hz)
    repeats = [t for t, *_ in published if t > 1.0]
    assert len(repeats) == pytest.approx(20, abs=1)
    assert all(b - a == pytest.approx(0.05, abs=1e-9) for a, b in zip(repeats, repeats[1:]))
    assert all(m[1] == last for m in published if m[0] > 1.0)


def test_without_autorepeat_only_changes_are_published():
    published = JoyEmulator(EXTREME_3D, autorepeat_rate=0.0).replay(flight(), until=3.0)
    # one message per changed axis, button or hat (two axes in one report give two), none at the
    # start (centred is what it was) or for repeats of a value
    assert [t for t, *_ in published] == pytest.approx([0.4, 0.5, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.0])


def test_a_malformed_capture_is_refused_with_its_name(tmp_path):
    bad = tmp_path / "bad.evdev"
    bad.write_bytes(b"not a capture\n")
    with pytest.raises(ValueError, match="bad.evdev: not a kite_joy capture"):
        read_capture(bad)
    with open(bad, "wb") as f:
        write_capture_header(f, EXTREME_3D)
        f.write(encode(0.0, EV_ABS, ABS_X, 3)[:-2])
    with pytest.raises(ValueError, match="bad.evdev: 22 trailing bytes"):
        read_capture(bad)


def test_without_a_device_kite_joy_exits_saying_what_it_looked_for():
    from kite_sim_ros.ros.joy_node import choose_device
    with pytest.raises(LookupError, match=r"/nonexistent/event\* .*\(/nonexistent does not exist\)"):
        choose_device("", "/nonexistent/event*")
    if os.path.isdir("/dev/input") and any(n.startswith("event") for n in os.listdir("/dev/input")):
        pytest.skip("this machine has input devices: the console check needs none")
    env = {**os.environ, "ROS_DOMAIN_ID": str(200 + os.getpid() % 30)}
    run = subprocess.run(_console("kite_joy", "kite_sim_ros.ros.joy_node"), env=env, capture_output=True, text=True, timeout=60)
    assert run.returncode == 1 and "no joystick found: looked for evdev devices /dev/input/event*" in run.stderr


def test_kite_joy_replays_a_capture_as_joy_messages(tmp_path):
    rclpy = pytest.importorskip("rclpy")
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import Joy
    capture = tmp_path / "session.evdev"
    with open(capture, "wb") as f:
        write_capture_header(f, EXTREME_3D)
        for event in flight():
            f.write(encode(*event))
    domain = 200 + os.getpid() % 30
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("listener", context=context)
    received = []
    node.create_subscription(Joy, "/joy", received.append, 100)
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    process = subprocess.Popen(_console("kite_joy", "kite_sim_ros.ros.joy_node") + ["--replay", str(capture)], env=env,
                               stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30.0
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        while process.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        executor.spin_once(timeout_sec=0.2)
        assert process.returncode == 0, process.stderr.read()
    finally:
        process.kill()
        node.destroy_node()
        rclpy.shutdown(context=context)
    right = [m for m in received if m.axes[0] == -1.0]
    assert right and all(m.header.frame_id == "joy" for m in received)
    assert any(m.buttons[0] == 1 for m in received) and received[-1].axes[3] == 1.0
