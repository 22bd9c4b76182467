"""Joysticks through the Linux evdev interface (/dev/input/event*), without compiled
dependencies: the event format of <linux/input.h>, the device's axes and buttons read by ioctl,
and a capture format (`kite_joy --record`) that holds the layout and the raw events so a session
can be replayed and tested without the stick.

Axis and button order follow SDL's Linux joystick driver (which the ROS joy node uses): absolute
axes in code order without the hats, then two axes per hat; buttons from BTN_JOYSTICK upwards,
then BTN_MISC up to it."""
from __future__ import annotations

import fcntl
import glob
import json
import os
import struct
from dataclasses import asdict, dataclass

EVENT = struct.Struct("llHHi")          # struct input_event: timeval, type, code, value
ABSINFO = struct.Struct("6i")           # value, minimum, maximum, fuzz, flat, resolution
EV_SYN, EV_KEY, EV_ABS = 0x00, 0x01, 0x03
ABS_X, ABS_HAT0X, ABS_HAT3Y, ABS_MAX = 0x00, 0x10, 0x17, 0x3F
BTN_MISC, BTN_JOYSTICK, KEY_MAX = 0x100, 0x120, 0x2FF
CAPTURE_MAGIC = "# kite_joy evdev capture "


@dataclass(frozen=True)
class AbsAxis:
    code: int
    minimum: int
    maximum: int


@dataclass(frozen=True)
class JoystickLayout:
    """What a device reports, in Joy order."""
    name: str
    axes: tuple[AbsAxis, ...]           # the sticks, without hats
    hats: tuple[int, ...]               # hat numbers 0..3 present
    buttons: tuple[int, ...]            # key codes

    @staticmethod
    def from_capabilities(name, absinfo: dict[int, tuple[int, int]], keys) -> "JoystickLayout":
        """From {abs code: (min, max)} and the key codes, ordered as SDL orders them."""
        axes = tuple(AbsAxis(c, *absinfo[c]) for c in sorted(absinfo)
                     if not ABS_HAT0X <= c <= ABS_HAT3Y)
        hats = tuple(sorted({(c - ABS_HAT0X) // 2 for c in absinfo if ABS_HAT0X <= c <= ABS_HAT3Y}))
        keys = sorted(set(keys))
        buttons = tuple([k for k in keys if k >= BTN_JOYSTICK] + [k for k in keys if BTN_MISC <= k < BTN_JOYSTICK])
        return JoystickLayout(name, axes, hats, buttons)

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @staticmethod
    def from_json(text: str) -> "JoystickLayout":
        d = json.loads(text)
        return JoystickLayout(d["name"], tuple(AbsAxis(**a) for a in d["axes"]), tuple(d["hats"]),
                              tuple(d["buttons"]))


def decode(data: bytes):
    """(time s, type, code, value) of each whole input_event in data."""
    for offset in range(0, len(data) - EVENT.size + 1, EVENT.size):
        sec, usec, kind, code, value = EVENT.unpack_from(data, offset)
        yield sec + 1e-6 * usec, kind, code, value


def encode(t: float, kind: int, code: int, value: int) -> bytes:
    sec = int(t)
    return EVENT.pack(sec, int(round((t - sec) * 1e6)), kind, code, value)


# -- a live device ---------------------------------------------------------------------------

def _ioc_read(nr: int, size: int) -> int:
    return (2 << 30) | (size << 16) | (ord("E") << 8) | nr


def _bits(fd, kind: int, top: int) -> list[int]:
    buf = bytearray((top + 8) // 8)
    fcntl.ioctl(fd, _ioc_read(0x20 + kind, len(buf)), buf)
    return [i for i in range(top + 1) if buf[i // 8] >> (i % 8) & 1]


def read_layout(fd) -> JoystickLayout:
    """The layout of an open evdev device (EVIOCGNAME, EVIOCGBIT, EVIOCGABS)."""
    name = bytearray(256)
    fcntl.ioctl(fd, _ioc_read(0x06, len(name)), name)
    absinfo = {}
    for code in _bits(fd, EV_ABS, ABS_MAX):
        info = bytearray(ABSINFO.size)
        fcntl.ioctl(fd, _ioc_read(0x40 + code, ABSINFO.size), info)
        _, low, high, *_ = ABSINFO.unpack(info)
        absinfo[code] = (low, high)
    return JoystickLayout.from_capabilities(name.split(b"\0")[0].decode(errors="replace"),
                                            absinfo, _bits(fd, EV_KEY, KEY_MAX))


def axis_values(fd, layout: JoystickLayout) -> list[tuple[int, int]]:
    """[(abs code, current value)] of the sticks and hats: the state before the first event."""
    values = []
    codes = [a.code for a in layout.axes] + [ABS_HAT0X + 2 * h + k for h in layout.hats for k in (0, 1)]
    for code in codes:
        info = bytearray(ABSINFO.size)
        fcntl.ioctl(fd, _ioc_read(0x40 + code, ABSINFO.size), info)
        values.append((code, ABSINFO.unpack(info)[0]))
    return values


def is_joystick(layout: JoystickLayout) -> bool:
    """An absolute X axis and a joystick or gamepad button, as udev's ID_INPUT_JOYSTICK asks."""
    return any(a.code == ABS_X for a in layout.axes) and any(b >= BTN_JOYSTICK for b in layout.buttons)


EVENT_GLOB = "/dev/input/event*"


def find_joysticks(pattern: str = EVENT_GLOB):
    """[(path, layout)] of the readable joysticks among the evdev devices."""
    found = []
    for path in sorted(glob.glob(pattern)):
        try:
            fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        except OSError:
            continue
        try:
            layout = read_layout(fd)
        except OSError:
            continue
        finally:
            os.close(fd)
        if is_joystick(layout):
            found.append((path, layout))
    return found


# -- captures -----------------------------------------------------------------------------------

def write_capture_header(f, layout: JoystickLayout) -> None:
    f.write((CAPTURE_MAGIC + layout.to_json() + "\n").encode())


def read_capture(path) -> tuple[JoystickLayout, list]:
    """The layout and the events of a capture file; ValueError naming the file if malformed."""
    with open(path, "rb") as f:
        header = f.readline().decode(errors="replace")
        if not header.startswith(CAPTURE_MAGIC):
            raise ValueError(f"{path}: not a kite_joy capture (no '{CAPTURE_MAGIC.strip()}' line)")
        try:
            layout = JoystickLayout.from_json(header[len(CAPTURE_MAGIC):])
        except (ValueError, KeyError, TypeError) as e:
            raise ValueError(f"{path}: line 1: bad layout: {e}") from None
        data = f.read()
    if len(data) % EVENT.size:
        raise ValueError(f"{path}: {len(data) % EVENT.size} trailing bytes: not whole events")
    return layout, list(decode(data))
