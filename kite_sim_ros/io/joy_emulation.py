"""The ROS joy node's behaviour (joystick_drivers/joy, the SDL one of Jazzy) on evdev events, so
kite_joy publishes the sensor_msgs/Joy a pilot's teleop config expects where that node is absent:

- axis values scaled as SDL's Linux driver does ([min, max] → [-32768, 32767]), then as joy_node
  does: a "smooth" deadzone and a sign flip, so left and forward are positive, in [-1, 1];
- two axes per hat after the sticks: +1 left / up, -1 right / down (as joy_node, which resets a
  hat axis only when the whole hat centres);
- a message on every change of an axis (after scaling), button or hat, and, while nothing
  changes, the last state again `autorepeat_rate` times a second (its loop wakes every interval
  and repeats once the last repeat is that old)."""
from __future__ import annotations

import math

from .evdev import ABS_HAT0X, ABS_HAT3Y, EV_ABS, EV_KEY, JoystickLayout

SDL_MIN, SDL_MAX = -32768, 32767


class JoyEmulator:
    def __init__(self, layout: JoystickLayout, deadzone: float = 0.05,
                 autorepeat_rate: float = 20.0, start: float = 0.0):
        if not 0.0 <= deadzone < 1.0:
            raise ValueError(f"deadzone must be in [0, 1) (got {deadzone})")
        if not 0.0 <= autorepeat_rate <= 1000.0:
            raise ValueError(f"autorepeat_rate must be in [0, 1000] Hz (got {autorepeat_rate})")
        self.layout = layout
        self.unscaled_deadzone = 32767.0 * deadzone
        self.scale = -1.0 / (1.0 - deadzone) / 32767.0
        self.autorepeat_rate = autorepeat_rate
        self.interval_ms = int(1000.0 / autorepeat_rate) if autorepeat_rate > 0 else 200
        self.axis_index = {a.code: i for i, a in enumerate(layout.axes)}
        self.hat_index = {h: len(layout.axes) + 2 * i for i, h in enumerate(layout.hats)}
        self.button_index = {code: i for i, code in enumerate(layout.buttons)}
        self.axes = [0.0] * (len(layout.axes) + 2 * len(layout.hats))
        self.buttons = [0] * len(layout.buttons)
        self.sdl_axes = [0] * len(layout.axes)
        self.hat_values = {h: [0, 0] for h in layout.hats}
        self.last_repeat = start
        self.next_wake = start + self.interval_ms / 1000.0

    # -- scaling -------------------------------------------------------------------------------
    def sdl_value(self, code: int, raw: int) -> int:
        axis = self.layout.axes[self.axis_index[code]]
        if axis.maximum == axis.minimum:
            return 0
        scale = (SDL_MAX - SDL_MIN) / (axis.maximum - axis.minimum)
        return min(SDL_MAX, max(SDL_MIN, math.floor((raw - axis.minimum) * scale + SDL_MIN + 0.5)))

    def ros_value(self, sdl: int) -> float:
        value = float(max(sdl, -32767))
        if value > self.unscaled_deadzone:
            value -= self.unscaled_deadzone
        elif value < -self.unscaled_deadzone:
            value += self.unscaled_deadzone
        else:
            value = 0.0
        return value * self.scale

    # -- events --------------------------------------------------------------------------------
    def _hat(self, code: int, raw: int) -> bool:
        hat = (code - ABS_HAT0X) // 2
        if hat not in self.hat_values:
            return False
        values = self.hat_values[hat]
        before = tuple(values)
        values[(code - ABS_HAT0X) % 2] = (raw > 0) - (raw < 0)
        if tuple(values) == before:
            return False                          # SDL sends no event for an unchanged hat
        i = self.hat_index[hat]
        x, y = values
        if x or y:
            if x:
                self.axes[i] = -float(x)          # left (-1 raw) → +1
            if y:
                self.axes[i + 1] = -float(y)      # up (-1 raw) → +1
        else:
            self.axes[i] = self.axes[i + 1] = 0.0
        return True

    def event(self, t: float, kind: int, code: int, value: int) -> bool:
        """Take one evdev event at time t; True when joy_node would publish now. Events SDL
        turns into nothing (reports, key repeats, unchanged values) do not wake its loop."""
        publish = False
        if kind == EV_ABS and code in self.axis_index:
            i = self.axis_index[code]
            sdl = self.sdl_value(code, value)
            if sdl == self.sdl_axes[i]:
                return False
            self.sdl_axes[i] = sdl
            new = self.ros_value(sdl)
            if self.axes[i] != new:                # published from the repeat branch, at once
                self.axes[i] = new
                self.last_repeat = t
                publish = True
        elif kind == EV_ABS and ABS_HAT0X <= code <= ABS_HAT3Y:
            if not self._hat(code, value):
                return False
            publish = True
        elif kind == EV_KEY and code in self.button_index and value in (0, 1):
            i = self.button_index[code]
            if self.buttons[i] == value:
                return False
            self.buttons[i] = value
            publish = True
        else:
            return False
        if not publish:
            publish = self._repeat_due(t)
        self.next_wake = t + self.interval_ms / 1000.0
        return publish

    def _repeat_due(self, t: float) -> bool:
        if self.autorepeat_rate > 0 and math.floor((t - self.last_repeat) * 1000.0 + 1e-6) >= self.interval_ms:
            self.last_repeat = t
            return True
        return False

    def wake(self, t: float) -> bool:
        """The loop woke without an event (its wait timed out); True: publish a repeat."""
        self.next_wake = t + self.interval_ms / 1000.0
        return self._repeat_due(t)

    def state(self) -> tuple[list[float], list[int]]:
        return list(self.axes), list(self.buttons)

    def replay(self, events, until: float | None = None):
        """[(time, axes, buttons)] joy_node would publish for these (time, type, code, value)
        events, with the timed-out wakes in between, up to `until` (default: the last event)."""
        published = []
        end = until if until is not None else (events[-1][0] if events else 0.0)
        for t, kind, code, value in list(events) + [(end, None, None, None)]:
            while self.next_wake <= t:
                wake = self.next_wake
                if self.wake(wake):
                    published.append((wake, *self.state()))
            if kind is not None and self.event(t, kind, code, value):
                published.append((t, *self.state()))
        return published
