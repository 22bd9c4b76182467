"""A flight read back from a bag (any bag with our topics, live or headless) as arrays."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from scipy.spatial.transform import Rotation

from ..io.bag_files import bag_metadata
from ..io.messages import (AUTOPILOT_STATE_TOPIC, AUTOPILOT_TOPICS, F_HIGH_TOPIC, F_LOW_TOPIC,
                           STATIC_TOPIC_TYPES, TF_STATIC_TOPIC, TF_TOPIC, TOPIC_TYPES,
                           WINCH_MODE_TOPIC)
from ..io.recorder import FLIGHT_STARTS, flight_info
from ..model.observables import WORLD_FROM_NED, wind_window_angles
from .cycles import cycle_statistics


@dataclass
class Flight:
    """Time series by topic name without the namespace: `series[name] = (t, values)`;
    `starts`: the times at which each flight of the bag begins (a reset starts the next)."""
    series: dict = field(default_factory=dict)
    starts: list = field(default_factory=lambda: [0.0])
    info: dict = field(default_factory=dict)     # scenario, description, kite, wind (the bag's)

    def __getitem__(self, name):
        return self.series[name]

    def __contains__(self, name):
        return name in self.series

    def flight(self, k: int) -> "Flight":
        """The k-th flight of the bag alone (k = -1: the last)."""
        starts = self.starts + [np.inf]
        k = range(len(self.starts))[k]
        low, high = starts[k], starts[k + 1]
        part = Flight(starts=[self.starts[k]], info=self.info)
        for name, (t, values) in self.series.items():
            keep = (t >= low) & (t < high)
            part.series[name] = (t[keep], values[keep] if isinstance(values, np.ndarray)
                                 else [v for v, x in zip(values, keep) if x])
        return part


def _relative(topic: str) -> str:
    """'/kite1/telemetry/airspeed' -> 'telemetry/airspeed' (the namespace dropped)."""
    parts = topic.strip("/").split("/")
    for k in range(len(parts)):
        rest = "/".join(parts[k:])
        if rest in _KNOWN:
            return rest
    return topic.strip("/")


_KNOWN = {*TOPIC_TYPES, *STATIC_TOPIC_TYPES, *AUTOPILOT_TOPICS}   # kite_sim's and kite_autopilot's
# drawing only: the particles and the pose are read from their own topics
_DRAWING_ONLY = {"markers", TF_TOPIC.strip("/"), TF_STATIC_TOPIC.strip("/")}


_STEP_TOPICS = set(TOPIC_TYPES)       # one message each a step (kite_sim's)


def _whole_steps(raw: dict) -> dict:
    """Only the steps every per-step topic has: a writer killed mid-step leaves some topics a
    message ahead of the others."""
    present = [name for name in raw if name in _STEP_TOPICS]
    if not present:
        return raw
    common = set.intersection(*({t for t, _ in raw[name]} for name in present))
    return {name: ([x for x in items if x[0] in common] if name in _STEP_TOPICS else items)
            for name, items in raw.items()}


def read_flight(folder) -> Flight:
    """Every topic of a bag folder into arrays; odom also yields attitude (FRD Euler angles
    relative to north = downwind, east = right, down) and body rates p, q, r. A bag of a
    killed writer reads too (its whole steps)."""
    raw: dict = {}
    with AnyReader([Path(folder)]) as reader:
        for connection, t, data in reader.messages():
            name = _relative(connection.topic)
            if name in _DRAWING_ONLY:
                continue
            raw.setdefault(name, []).append((t, reader.deserialize(data, connection.msgtype)))
    custom = bag_metadata(folder).get("custom_data", {}) or {}
    starts = custom.get(FLIGHT_STARTS, "0").split()
    flight = Flight(starts=[int(s) / 1e9 for s in starts], info=flight_info(custom))
    for name, items in _whole_steps(raw).items():
        t = np.array([x[0] for x in items]) / 1e9
        msgs = [x[1] for x in items]
        if name == "odom":
            pos = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                            for m in msgs])
            q = np.array([[m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                           m.pose.pose.orientation.z, m.pose.pose.orientation.w] for m in msgs])
            rates = np.array([[m.twist.twist.angular.x, -m.twist.twist.angular.y,
                               -m.twist.twist.angular.z] for m in msgs])      # FLU -> FRD
            flu = Rotation.from_quat(q).as_matrix()
            frd = flu @ np.diag([1.0, -1.0, -1.0])
            yaw, pitch, roll = Rotation.from_matrix(WORLD_FROM_NED @ frd).as_euler("ZYX").T
            flight.series["position"] = (t, pos)
            flight.series["euler"] = (t, np.column_stack([roll, pitch, yaw]))
            flight.series["body_rates"] = (t, rates)
        elif name in ("tether/particles", "kite/particles"):
            flight.series[name] = (t, [np.array([[p.position.x, p.position.y, p.position.z]
                                                 for p in m.poses]) for m in msgs])
        elif name in ("surfaces/state", "winch/state"):
            flight.series[name] = (t, np.array([list(m.position) + list(m.velocity) + list(m.effort)
                                                for m in msgs]))
        elif name == "telemetry":                      # every value by name, stamped
            for k, value_name in enumerate(msgs[0].name if msgs else []):
                flight.series.setdefault(f"telemetry/{value_name}",
                                         (t, np.array([m.position[k] for m in msgs])))
        elif name == "wind":
            flight.series[name] = (t, np.array([[m.vector.x, m.vector.y, m.vector.z] for m in msgs]))
        else:
            flight.series[name] = (t, np.array([m.data for m in msgs]))
    return flight


def latest_at(flight: Flight, topic: str, t, before):
    """The value of a topic at each time in t: the last one published at or before it, `before`
    until the first (as for the initial state, which no step has reached yet)."""
    topic_t, values = flight[topic]
    index = np.searchsorted(topic_t, t, side="right") - 1
    return np.where(index >= 0, np.asarray(values, dtype=object)[np.clip(index, 0, None)], before)


def phases_at(flight: Flight, t) -> np.ndarray:
    """The autopilot's phase at each time in t ("" before the first)."""
    return latest_at(flight, AUTOPILOT_STATE_TOPIC, t, "")


def flight_cycles(flight: Flight) -> list[dict]:
    """The pumping cycles of a flight the autopilot flew (analysis/cycles.py); [] without one.
    The force band needs the winch controller's mode and limits (bags recorded before they
    were published have none)."""
    if AUTOPILOT_STATE_TOPIC not in flight:
        return []
    t, winch = flight["winch/state"]
    power = np.interp(t, *flight["power"])
    airspeed = np.interp(t, *flight["telemetry/airspeed"])
    extra = {}
    if all(topic in flight for topic in (WINCH_MODE_TOPIC, F_LOW_TOPIC, F_HIGH_TOPIC)):
        extra = {"winch_mode": latest_at(flight, WINCH_MODE_TOPIC, t, ""),
                 "f_low": latest_at(flight, F_LOW_TOPIC, t, np.nan).astype(float),
                 "f_high": latest_at(flight, F_HIGH_TOPIC, t, np.nan).astype(float)}
    if "telemetry/angle_of_attack" in flight:
        extra["alpha"] = np.interp(t, *flight["telemetry/angle_of_attack"])
    position_t, position = flight["position"]
    extra["height"] = np.interp(t, position_t, position[:, 2])
    extra["elevation"], extra["azimuth"] = wind_window_angles(
        np.column_stack([np.interp(t, position_t, position[:, k]) for k in range(3)]))
    if "wind" in flight:
        wind_t, wind = flight["wind"]
        extra["wind_speed"] = np.interp(t, wind_t, np.hypot(wind[:, 0], wind[:, 1]))
    if "telemetry/quasi_steady_force" in flight:         # recorded since the power curve
        extra["quasi_steady_force"] = np.interp(t, *flight["telemetry/quasi_steady_force"])
    return cycle_statistics(t, phases_at(flight, t), power, winch[:, 2], winch[:, 0], winch[:, 1],
                            airspeed, **extra)


def flight_summary(flight: Flight) -> dict:
    """The statistics of kite_run's summary, from the bag alone."""
    t, _ = flight["position"]
    winch_t, winch = flight["winch/state"]
    power = flight["power"][1][1:]
    deg = np.degrees
    speed = flight["telemetry/airspeed"][1][1:]
    alpha = flight["telemetry/angle_of_attack"][1][1:]
    beta = flight["telemetry/sideslip"][1][1:]
    return {
        "sim_time": float(t[-1]),
        "mean_power": float(np.mean(power)), "peak_power": float(np.max(power)),
        "tether_reeled_out": float(winch[-1, 0] - winch[0, 0]),
        "airspeed_min": float(speed.min()), "airspeed_max": float(speed.max()),
        "alpha_min_deg": float(deg(alpha.min())), "alpha_max_deg": float(deg(alpha.max())),
        "beta_min_deg": float(deg(beta.min())), "beta_max_deg": float(deg(beta.max())),
        **({"pumping_cycles": flight_cycles(flight)} if AUTOPILOT_STATE_TOPIC in flight else {}),
    }
