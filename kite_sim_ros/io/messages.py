"""The one conversion from an Observation to ROS 2 messages, as plain data (nested dicts with the
messages' field names), for the recorder and the live node alike (docs/design.md §2).

World frame `map` = the wind frame; the body is published in FLU (REP 103) as the frame
`<prefix>kite/base_link` (the prefix, e.g. `kite2/`, keeps several kites apart on one /tf), while
the model's body frame is FRD: FRD -> FLU negates y and z, and the orientation becomes
q ⊗ (rotation by π about x): (w, x, y, z) -> (-x, w, z, -y).
"""
from __future__ import annotations

import ast
import math
import re
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..control.commands import SURFACES

WORLD_FRAME = "map"
BODY_FRAME = "kite/base_link"
WINCH_FRAME = "winch"             # the ground station at the world origin (on /tf_static)
FLOAT64 = "std_msgs/msg/Float64"
JOINT_STATE = "sensor_msgs/msg/JointState"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
TF_TOPIC, TF_STATIC_TOPIC = "/tf", "/tf_static"       # global, as tf2 has them

TOPIC_TYPES = {
    "odom": "nav_msgs/msg/Odometry",
    TF_TOPIC: TF_MESSAGE,
    "tether/particles": "geometry_msgs/msg/PoseArray",
    "kite/particles": "geometry_msgs/msg/PoseArray",
    "surfaces/state": JOINT_STATE,
    "winch/state": JOINT_STATE,
    "power": FLOAT64,
    "wind": "geometry_msgs/msg/Vector3Stamped",
    "markers": "visualization_msgs/msg/MarkerArray",
    # every telemetry value of the step by name (`position`), stamped like odom
    "telemetry": JOINT_STATE,
}
# published once (transient local) and at the start of every bag file
STATIC_TOPIC_TYPES = {TF_STATIC_TOPIC: TF_MESSAGE}
# telemetry/<name>: std_msgs/Float64, from the Observation attribute of the same name (unstamped,
# one topic a value, for plotting tools that want them so)
TELEMETRY = ("airspeed", "angle_of_attack", "sideslip", "lift_coefficient", "drag_coefficient",
             "lift_to_drag", "lift_to_drag_with_tether", "elevation", "azimuth", "course", "height",
             "power_harvesting_factor", "tether_force_kite", "lift", "drag",
             "quasi_steady_force")
# the particle model's mass properties in body axes (the rigidity check, thesis Fig 7.4)
MASS_TELEMETRY = ("Ixx", "Iyy", "Izz", "Ixz", "cg_x", "cg_y", "cg_z")
TOPIC_TYPES.update({f"telemetry/{name}": FLOAT64 for name in TELEMETRY + MASS_TELEMETRY})
# published by kite_autopilot (and recorded by kite_run when the autopilot flies)
STRING = "std_msgs/msg/String"
AUTOPILOT_STATE_TOPIC = "autopilot/state"
# the winch controller's selected channel and the force limits it works to (NaN: not in charge)
WINCH_MODE_TOPIC, F_LOW_TOPIC, F_HIGH_TOPIC = "autopilot/winch_mode", "autopilot/f_low", "autopilot/f_high"
AUTOPILOT_TOPICS = {AUTOPILOT_STATE_TOPIC: STRING, WINCH_MODE_TOPIC: STRING, F_LOW_TOPIC: FLOAT64,
                    F_HIGH_TOPIC: FLOAT64}


@dataclass(frozen=True)
class Qos:
    """What a publisher offers (the live node's, and a bag's offered_qos_profiles)."""
    depth: int = 10
    transient_local: bool = False


# tf2's own: the dynamic broadcaster keeps 100, the static one 1, latched
TOPIC_QOS = {TF_TOPIC: Qos(depth=100), TF_STATIC_TOPIC: Qos(depth=1, transient_local=True)}


def topic_qos(topic: str) -> Qos:
    return TOPIC_QOS.get(topic, Qos())


def absolute(topic: str, namespace: str = "") -> str:
    """A topic's full name: relative ones under the namespace, '/tf' stays '/tf'."""
    if topic.startswith("/"):
        return topic
    namespace = namespace.rstrip("/")
    return f"{namespace}/{topic}" if namespace else f"/{topic}"


def frame_prefix(namespace: str) -> str:
    """The default frame prefix of a node namespace: '/kite2' -> 'kite2/', '/' -> ''."""
    name = namespace.strip("/")
    return f"{name}/" if name else ""


def force_limits(out) -> tuple[float, float]:
    """(f_low, f_high) an AutopilotOutput's winch controller works to; NaN when none is in charge."""
    return out.force_limits if out.force_limits is not None else (math.nan, math.nan)


def autopilot_messages(out) -> dict:
    """{topic: message as plain data} for one AutopilotOutput."""
    f_low, f_high = force_limits(out)
    return {AUTOPILOT_STATE_TOPIC: {"data": out.phase}, WINCH_MODE_TOPIC: {"data": out.winch_mode},
            F_LOW_TOPIC: {"data": float(f_low)}, F_HIGH_TOPIC: {"data": float(f_high)}}


def stamp(t: float) -> dict:
    """builtin_interfaces/Time of a simulation time in seconds."""
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return {"sec": int(sec), "nanosec": nanosec}


def time_ns(t: float) -> int:
    """Simulation time in integer nanoseconds (the bag's log time)."""
    s = stamp(t)
    return s["sec"] * 1_000_000_000 + s["nanosec"]


def _vector(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def flu_quaternion(q_wxyz) -> dict:
    """geometry_msgs/Quaternion of the FLU body from the FRD body's (w, x, y, z)."""
    w, x, y, z = q_wxyz
    return {"x": float(w), "y": float(z), "z": float(-y), "w": float(-x)}


def _along(direction) -> dict:
    """The quaternion that turns x onto `direction` (x, y, z floats; shortest arc; identity for
    a zero one). In math on floats: seven of them a step cost 5 µs, in numpy 35."""
    x, y, z = direction
    length = math.sqrt(x * x + y * y + z * z)
    if not length > 0.0:
        return IDENTITY
    x, y, z = x / length, y / length, z / length
    w = 1.0 + x
    if w < 1e-12:                                   # x turned onto -x: half a turn about z
        return {"x": 0.0, "y": 0.0, "z": 1.0, "w": 0.0}
    norm = math.sqrt(z * z + y * y + w * w)     # of (0, -z, y, w) = (x × d, 1 + x·d)
    return {"x": 0.0, "y": -z / norm, "z": y / norm, "w": w / norm}


def _pose_array(header: dict, points, orientations) -> dict:
    return {"header": header, "poses": [{"position": _vector(p), "orientation": q}
                                        for p, q in zip(points, orientations)]}


def tether_orientations(points) -> list:
    """Each tether particle's x axis along the tether towards the kite (the last, the
    attachment point, along the last segment)."""
    segments = np.diff(np.asarray(points, float), axis=0).tolist()
    return [_along(v) for v in segments] + [_along(segments[-1]) if segments else IDENTITY]


def _transform(header, child, translation, rotation) -> dict:
    return {"header": header, "child_frame_id": child,
            "transform": {"translation": _vector(translation), "rotation": rotation}}


def observation_messages(obs, *, prefix: str = "", t: float | None = None,
                         topics=None) -> dict:
    """{topic: message as plain data} for one Observation (relative topic names but the global
    /tf); stamped with t (default: the observation's time), frames prefixed with `prefix`;
    `topics` (a set of names, None: all): only those are built (a bag of three topics need not
    pay for the tether's orientations and the markers)."""
    header = {"stamp": stamp(obs.time if t is None else t), "frame_id": WORLD_FRAME}
    flu = np.array([1.0, -1.0, -1.0])
    body = flu_quaternion(obs.quaternion)

    def odom():
        body_velocity = obs.attitude.T @ obs.velocity * flu
        return {"header": header, "child_frame_id": prefix + BODY_FRAME,
                "pose": {"pose": {"position": _vector(obs.position), "orientation": body},
                         "covariance": [0.0] * 36},
                "twist": {"twist": {"linear": _vector(body_velocity),
                                    "angular": _vector(obs.body_rates * flu)},
                          "covariance": [0.0] * 36}}

    builders = {
        "odom": odom,
        TF_TOPIC: lambda: {"transforms": [_transform(header, prefix + BODY_FRAME, obs.position,
                                                     body)]},
        "tether/particles": lambda: _pose_array(header, obs.tether_positions,
                                                tether_orientations(obs.tether_positions)),
        # the kite's particles are one rigid body: each has its attitude
        "kite/particles": lambda: _pose_array(header, obs.kite_positions,
                                              [body] * len(obs.kite_positions)),
        "surfaces/state": lambda: {"header": header, "name": list(SURFACES),
                                   "position": [float(d) for d in obs.deflections],
                                   "velocity": [], "effort": []},
        "winch/state": lambda: {"header": header, "name": ["winch"],
                                "position": [float(obs.tether_length)],
                                "velocity": [float(obs.reel_out_speed)],
                                "effort": [float(obs.tether_force_ground)]},
        "power": lambda: {"data": float(obs.power)},
        "wind": lambda: {"header": header, "vector": _vector(obs.wind)},
        "markers": lambda: {"markers": kite_markers(header, obs)},
    }
    messages = {topic: build() for topic, build in builders.items()
                if topics is None or topic in topics}
    if topics is None or any(topic.startswith("telemetry") for topic in topics):
        telemetry = telemetry_values(obs)
        single = {"telemetry": {"header": header, "name": list(telemetry),
                                "position": list(telemetry.values()), "velocity": [],
                                "effort": []}}
        single.update((f"telemetry/{name}", {"data": value}) for name, value in telemetry.items())
        messages.update((topic, message) for topic, message in single.items()
                        if topics is None or topic in topics)
    return messages


def telemetry_values(obs) -> dict:
    """{name: value} of TELEMETRY and MASS_TELEMETRY for one Observation."""
    values = {name: float(getattr(obs, name)) for name in TELEMETRY}
    mp = obs.mass_properties
    values.update({name: float(mp[name]) for name in MASS_TELEMETRY[:4]})
    values.update({f"cg_{axis}": float(v) for axis, v in zip("xyz", mp["cg"])})
    return values


def static_messages(*, prefix: str = "", t: float = 0.0) -> dict:
    """/tf_static: the winch at the world origin."""
    header = {"stamp": stamp(t), "frame_id": WORLD_FRAME}
    return {TF_STATIC_TOPIC: {"transforms": [
        _transform(header, prefix + WINCH_FRAME, (0.0, 0.0, 0.0), IDENTITY)]}}


LINE_STRIP, LINE_LIST = 4, 5     # visualization_msgs/Marker types
HT_TO_WING_SPAN = 0.25           # the HT is drawn through m4 at this fraction of m2-m3


def _marker(header, marker_id, kind, points, width, rgba) -> dict:
    r, g, b, a = rgba
    return {"header": header, "ns": "kite", "id": marker_id, "type": kind, "action": 0,
            "pose": {"position": _vector((0, 0, 0)), "orientation": IDENTITY},
            "scale": _vector((width, 0.0, 0.0)), "color": {"r": r, "g": g, "b": b, "a": a},
            "points": [_vector(p) for p in points]}


def kite_lines(obs) -> list:
    """The kite drawn as lines between its particles, pairs of points in `map`: the wing m3-m2,
    the fuselage m1-m4, the fin m4-m5, and the HT through m4 along the span."""
    p = obs.kite_positions
    span = p[2] - p[3]
    ht = HT_TO_WING_SPAN * span / 2.0
    return [p[3], p[2], p[1], p[4], p[4], p[5], p[4] - ht, p[4] + ht]


# colours are float32 in the message: binary fractions survive the round trip exactly
KITE_COLOUR, TETHER_COLOUR = (0.875, 0.875, 0.9375, 1.0), (1.0, 0.5, 0.0, 1.0)


def kite_markers(header: dict, obs) -> list:
    """The kite (kite_lines) and the tether as a line strip, in `map`."""
    return [_marker(header, 0, LINE_LIST, kite_lines(obs), 0.08, KITE_COLOUR),
            _marker(header, 1, LINE_STRIP, obs.tether_positions, 0.03, TETHER_COLOUR)]


# --- message definitions (the ros2msg schema text of a bag) ----------------------------------

_BUILTIN = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
            "int32", "uint32", "int64", "uint64", "string", "wstring"}
_SEPARATOR = "=" * 80


def _share_dirs():
    import os
    prefixes = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return [p / "share" for p in prefixes] + [Path(sys.prefix) / "share"]


# tf2_msgs comes as no wheel (make venv builds it, tools/build_tf2_msgs.sh): its definition
# (geometry2, BSD-3-Clause) for bags written where it is not built
EMBEDDED = {TF_MESSAGE: "geometry_msgs/TransformStamped[] transforms\n"}


@lru_cache(maxsize=None)
def msg_text(type_name: str) -> str:
    """The .msg text of pkg/msg/Type from the installed interface packages."""
    pkg, _, name = type_name.split("/")
    for share in _share_dirs():
        path = share / pkg / "msg" / f"{name}.msg"
        if path.is_file():
            return path.read_text()
    if type_name in EMBEDDED:
        return EMBEDDED[type_name]
    raise FileNotFoundError(f"message definition {type_name} not found under "
                            + ", ".join(map(str, _share_dirs())))


@lru_cache(maxsize=None)
def field_defaults(type_name: str) -> dict:
    """{field: default} of the fields the .msg of pkg/msg/Type gives a default (`float64 w 1`,
    `string s "a"`, `int32[] v [1, 2]`; a constant has `=` instead)."""
    defaults = {}
    for line in msg_text(type_name).splitlines():
        parts = line.split("#", 1)[0].split(None, 2)
        if len(parts) < 3 or "=" in parts[1] or parts[2].startswith("="):
            continue
        value = parts[2].strip()
        try:
            defaults[parts[1]] = ast.literal_eval(value)
        except (ValueError, SyntaxError):          # true/false, or an unquoted string
            defaults[parts[1]] = {"true": True, "false": False}.get(value.lower(), value)
    return defaults


def _field_types(pkg: str, text: str):
    """The complex types a .msg text uses, in order, as pkg/msg/Type."""
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        base = re.sub(r"\[.*\]$", "", line.split()[0])   # constants and defaults are primitive
        base = re.sub(r"<=\d+$", "", base)
        if base in _BUILTIN:
            continue
        if base == "Header":
            yield "std_msgs/msg/Header"
        elif "/" in base:
            dep_pkg, dep = base.split("/")[0], base.split("/")[-1]
            yield f"{dep_pkg}/msg/{dep}"
        else:
            yield f"{pkg}/msg/{base}"


@lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """rosbag2's ros2msg schema: the root .msg text, then every dependency once, depth first,
    each after a line of 80 '=' and `MSG: pkg/Type`, the type as the fields spell it (Jazzy's
    rosbag2 does; Foxglove's parser finds `std_msgs/Header` under no other name)."""
    order, seen = [], {type_name}

    def visit(name):
        for dep in _field_types(name.split("/")[0], msg_text(name)):
            if dep not in seen:
                seen.add(dep)
                order.append(dep)
                visit(dep)

    visit(type_name)
    parts = [msg_text(type_name).rstrip("\n")]
    for dep in order:
        pkg, _, name = dep.split("/")
        parts += [_SEPARATOR, f"MSG: {pkg}/{name}", msg_text(dep).rstrip("\n")]
    return "\n".join(parts) + "\n"


@lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """The type's RIHS01 hash (REP 2011) from the interface package's type description, as
    Jazzy's rosbag2 records it; "" where the package ships none."""
    import json
    pkg, _, name = type_name.split("/")
    for share in _share_dirs():
        path = share / pkg / "msg" / f"{name}.json"
        if path.is_file():
            hashes = json.loads(path.read_text()).get("type_hashes", [])
            return next((h["hash_string"] for h in hashes if h["type_name"] == type_name), "")
    return ""
