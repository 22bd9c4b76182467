"""Bags: rosbag2 MCAP conventions, round trips through rosbags and mcap, kill and signal safety."""
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from mcap_ros2._dynamic import serialize_dynamic

from kite_sim_ros.io.cdr import cdr_encoder
from kite_sim_ros.io.messages import (AUTOPILOT_TOPICS, MASS_TELEMETRY, STATIC_TOPIC_TYPES,
                                      TELEMETRY, TOPIC_TYPES, absolute, flu_quaternion,
                                      message_definition, observation_messages, stamp,
                                      static_messages, tether_orientations)
from kite_sim_ros.io.recorder import BagRecorder, qos_profiles
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.sim.simulator import Simulator
from kite_sim_ros.sim.solvers import SolverSettings

HERE = Path(__file__).resolve().parent



def test_the_encoder_writes_mcap_ros2s_bytes_for_every_topic():
    # two independent CDR serializers of the same ros2msg schema: rosbags' (the recorder's,
    # io/cdr.py) and mcap_ros2's, on every topic of a flying step with its arrays, strings,
    # nested messages and sequences of them, and on fields the data leaves out
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=35.0))
    o = sim.step(0.02, Inputs(aileron=0.05, winch_speed=1.0))
    messages = {**observation_messages(o, prefix="kite2/"), **static_messages(prefix="kite2/")}
    types = {**TOPIC_TYPES, **STATIC_TOPIC_TYPES}
    messages.update({topic: {"data": 1.5 if kind.endswith("Float64") else "power"}
                     for topic, kind in AUTOPILOT_TOPICS.items()})
    types.update(AUTOPILOT_TOPICS)
    messages["sparse"], types["sparse"] = {"header": {"frame_id": "w"}}, "nav_msgs/msg/Odometry"
    assert len(messages) == len(types) > 30
    for topic, message in messages.items():
        name = types[topic]
        reference = serialize_dynamic(name, message_definition(name))[name](message)
        assert cdr_encoder(name)(message) == bytes(reference), topic


def test_every_topics_bytes_decode_in_rclpy_to_the_message_the_node_would_build():
    """The live node publishes the encoder's bytes as they are (publish_raw): what an rclpy
    subscriber decodes from them (rmw's own deserializer) is the ROS message of the same plain
    data, field for field, on every topic of a flying step."""
    from rclpy.serialization import deserialize_message
    from kite_sim_ros.ros.convert import message_class, to_ros
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=35.0))
    o = sim.step(0.02, Inputs(aileron=0.05, winch_speed=1.0))
    messages = observation_messages(o, prefix="kite2/")
    assert len(messages) > 30
    for topic, message in messages.items():
        name = TOPIC_TYPES[topic]
        decoded = deserialize_message(cdr_encoder(name)(message), message_class(name))
        assert decoded == to_ros(name, message), topic


def test_a_bag_from_the_nodes_bytes_is_the_bag_from_the_observations_also_across_a_reset(
        tmp_path, monkeypatch):
    """BagRecorder.write_observation(o, encoded), the live node's path, writes the bytes it is
    given while the bag's time is the flight's (it builds no message); after a reset (the bag's
    stamps run on from the last flight's) it builds the messages again: both bags hold the same
    messages at the same log times, to the byte."""
    import kite_sim_ros.io.recorder as recorder_module
    built = []
    monkeypatch.setattr(recorder_module, "observation_messages",
                        lambda *a, **k: built.append(1) or observation_messages(*a, **k))
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=35.0))
    encoders = {topic: cdr_encoder(name) for topic, name in TOPIC_TYPES.items()}
    with BagRecorder(tmp_path / "plain") as plain, BagRecorder(tmp_path / "given") as given:
        for flight in range(2):
            sim.reset()
            for _ in range(5):
                o = sim.step(0.02, Inputs(aileron=0.05, winch_speed=1.0))
                encoded = {topic: encoders[topic](data)
                           for topic, data in observation_messages(o).items()}
                plain.write_observation(o)
                before = len(built)
                given.write_observation(o, encoded)
                assert len(built) - before == flight       # 0: the bytes given; 1: built again
        assert given.flight_starts == plain.flight_starts and len(given.flight_starts) == 2

    def records(folder):
        with open(folder / f"{folder.name}_0.mcap", "rb") as f:
            return [(channel.topic, message.log_time, message.data)
                    for _, channel, message in make_reader(f).iter_messages(log_time_order=False)]
    assert records(tmp_path / "given") == records(tmp_path / "plain")
    assert len(records(tmp_path / "plain")) == 10 * len(TOPIC_TYPES) + len(STATIC_TOPIC_TYPES)


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """A short recorded flight: the observations and the bag."""
    sim = Simulator("ap2_thesis", environment=Environment(v_ref=35.0),
                    solver=SolverSettings(name="radau5ode"))
    folder = tmp_path_factory.mktemp("bags") / "flight"
    observations = [sim.observation]
    with BagRecorder(folder) as recorder:
        recorder.write_observation(sim.observation)
        for _ in range(50):
            observations.append(sim.step(0.02, Inputs(aileron=0.05, winch_speed=1.0)))
            recorder.write_observation(observations[-1])
    return observations, folder


def _plain(value):
    """A decoded message (rosbags or mcap_ros2 object) as nested plain data."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if hasattr(value, "__slots__") or hasattr(value, "__dataclass_fields__") or hasattr(value, "__dict__"):
        names = getattr(value, "__dataclass_fields__", None) or getattr(value, "__slots__", None) \
            or vars(value)
        return {n: _plain(getattr(value, n)) for n in names if not n.startswith("_")}
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def _assert_same(got, want, where=""):
    if isinstance(want, dict):
        for key, value in want.items():
            _assert_same(got[key], value, f"{where}.{key}")
    elif isinstance(want, list):
        assert len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want)):
            _assert_same(g, w, f"{where}[{i}]")
    elif isinstance(want, float):
        assert got == want, where          # CDR float64 round-trips exactly
    else:
        assert got == want, where


def test_every_message_round_trips_through_rosbags(flight):
    observations, folder = flight
    want = {}
    for o in observations:
        for topic, message in observation_messages(o).items():
            want.setdefault(absolute(topic), []).append(message)
    with AnyReader([folder]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == \
            {absolute(t): ty for t, ty in {**TOPIC_TYPES, **STATIC_TOPIC_TYPES}.items()}
        got = {}
        for connection, timestamp, raw in reader.messages():
            got.setdefault(connection.topic, []).append(
                (timestamp, _plain(reader.deserialize(raw, connection.msgtype))))
    for topic, messages in want.items():
        assert len(got[topic]) == len(messages) == len(observations)
        for (timestamp, message), expected, o in zip(got[topic], messages, observations):
            assert timestamp == round(o.time * 1e9)               # log time = simulation time
            _assert_same(message, expected, topic)


def test_every_message_round_trips_through_mcap(flight):
    observations, folder = flight
    expected = {absolute(t): m for t, m in observation_messages(observations[-1]).items()}
    last = {}
    with open(folder / "flight_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == "ros2"
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
            assert schema.data.decode() == message_definition(schema.name)
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            qos = yaml.safe_load(channel.metadata["offered_qos_profiles"])
            assert qos == qos_profiles(channel.topic)
            assert qos[0]["reliability"] == "reliable"
            assert qos[0]["depth"] == {"/tf": 100, "/tf_static": 1}.get(channel.topic, 10)
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert message.log_time == message.publish_time
            last[channel.topic] = _plain(decoded)
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert "rosbag2" in records
    info = yaml.safe_load(records["rosbag2"]["serialized_metadata"])["rosbag2_bagfile_information"]
    assert info["message_count"] == len(observations) * len(TOPIC_TYPES) + len(STATIC_TOPIC_TYPES)
    for topic, message in expected.items():
        _assert_same(last[topic], message, topic)


def test_message_frames_and_conventions(flight):
    observations, _ = flight
    o = observations[-1]
    m = observation_messages(o)
    assert m["odom"]["header"]["frame_id"] == "map" and m["odom"]["child_frame_id"] == "kite/base_link"
    assert m["odom"]["header"]["stamp"] == stamp(o.time)
    # FLU: body y and z of FRD negated; the FLU nose axis is the FRD one
    q = m["odom"]["pose"]["pose"]["orientation"]
    w, x, y, z = q["w"], q["x"], q["y"], q["z"]
    r_flu = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    np.testing.assert_allclose(r_flu, o.attitude @ np.diag([1.0, -1.0, -1.0]), atol=1e-9)
    twist = m["odom"]["twist"]["twist"]
    assert twist["angular"]["y"] == pytest.approx(-o.body_rates[1])
    assert math.hypot(*[twist["linear"][k] for k in "xyz"]) == pytest.approx(np.linalg.norm(o.velocity))
    assert m["winch/state"]["effort"] == [o.tether_force_ground]
    assert len(m["tether/particles"]["poses"]) == 7 and len(m["kite/particles"]["poses"]) == 6
    assert set(TELEMETRY) >= {"airspeed", "angle_of_attack", "sideslip", "lift_coefficient",
                              "drag_coefficient", "lift_to_drag", "elevation", "azimuth", "course",
                              "height", "power_harvesting_factor"}
    assert flu_quaternion((1.0, 0.0, 0.0, 0.0)) == {"x": 1.0, "y": 0.0, "z": -0.0, "w": -0.0}
    # every telemetry value by name in one message stamped like odom, equal to its own topic's
    telemetry = m["telemetry"]
    assert telemetry["header"] == m["odom"]["header"]
    assert telemetry["name"] == list(TELEMETRY + MASS_TELEMETRY)
    assert telemetry["position"] == [m[f"telemetry/{n}"]["data"] for n in telemetry["name"]]
    assert telemetry["position"][telemetry["name"].index("airspeed")] == o.airspeed
    # /tf carries odom's pose; the particles' orientations: the kite's attitude, the tether's
    # x axes along the tether towards the kite
    transform, = m["/tf"]["transforms"]
    assert transform["child_frame_id"] == m["odom"]["child_frame_id"]
    assert transform["transform"]["rotation"] == m["odom"]["pose"]["pose"]["orientation"]
    assert all(p["orientation"] == q for p in m["kite/particles"]["poses"])
    poses = m["tether/particles"]["poses"]
    for a, b in zip(poses, poses[1:]):
        q = a["orientation"]
        x_axis = np.array([1 - 2 * (q["y"] ** 2 + q["z"] ** 2), 2 * (q["x"] * q["y"] + q["w"] * q["z"]),
                           2 * (q["x"] * q["z"] - q["w"] * q["y"])])
        d = np.array([b["position"][k] - a["position"][k] for k in "xyz"])
        np.testing.assert_allclose(x_axis, d / np.linalg.norm(d), atol=1e-12)
    kite, tether = m["markers"]["markers"]
    ends = np.array([[q["x"], q["y"], q["z"]] for q in kite["points"]])
    np.testing.assert_array_equal(ends[:2], o.kite_positions[[3, 2]])    # the wing, tip to tip
    np.testing.assert_array_equal(ends[4:6], o.kite_positions[[4, 5]])   # the fin
    assert tether["type"] == 4 and len(tether["points"]) == len(o.tether_positions)


def _child(folder, flush_seconds):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, str(HERE / "record_child.py"), str(folder),
                             str(flush_seconds)], stdout=subprocess.PIPE, text=True, env=env)


def _progress_until(child, sim_time, wall_seconds=0.0):
    """Progress lines until the child reached sim_time and ran wall_seconds since its first."""
    progress = []
    for line in child.stdout:
        wall, t = map(float, line.split())
        progress.append((wall, t))
        if t >= sim_time and wall - progress[0][0] >= wall_seconds:
            return progress
    raise AssertionError("the recording child stopped early")


def test_a_tether_orientation_turns_x_onto_its_segment_also_backwards_and_when_it_has_none():
    rng = np.random.default_rng(5)
    points = np.cumsum(rng.normal(size=(9, 3)), axis=0)
    points[4] = points[3]                                   # a segment of zero length
    points[6] = points[5] - np.array([2.0, 0.0, 0.0])       # one exactly along -x
    orientations = tether_orientations(points)
    assert len(orientations) == len(points)
    roundoff = 20 * 2 * np.finfo(float).eps / 2       # ~20 roundings of numbers up to 2
    for k, q in enumerate(orientations):
        x, y, z, w = q["x"], q["y"], q["z"], q["w"]
        assert x * x + y * y + z * z + w * w == pytest.approx(1.0, abs=roundoff)
        d = points[min(k + 1, len(points) - 1)] - points[min(k, len(points) - 2)]
        if not np.any(d):
            assert q == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
            continue
        x_axis = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
        np.testing.assert_allclose(x_axis, d / np.linalg.norm(d), atol=roundoff)


def _last_odom_time(folder):
    with AnyReader([folder]) as reader:
        odom = [c for c in reader.connections if c.topic == "/odom"]
        return max(t for _, t, _ in reader.messages(connections=odom)) / 1e9


def test_a_killed_recording_keeps_all_but_the_last_second(tmp_path):
    folder = tmp_path / "killed"
    child = _child(folder, 0.5)                     # the recorder's default interval
    progress = _progress_until(child, 2.0, wall_seconds=3.0)   # several flushes have happened
    killed_at = time.monotonic()
    child.send_signal(signal.SIGKILL)
    child.wait()
    last = _last_odom_time(folder)
    # everything the child had reached one flush interval (plus scheduling slack) before the kill
    reached = max(t for wall, t in progress if wall <= killed_at - 1.0 - 0.25)
    assert reached <= last <= progress[-1][1]


def test_sigterm_closes_the_bag_cleanly(tmp_path):
    folder = tmp_path / "stopped"
    child = _child(folder, 10.0)
    progress = _progress_until(child, 2.0)
    child.send_signal(signal.SIGTERM)
    tail, _ = child.communicate(timeout=60)       # keep reading: the child flushes stdout at exit
    progress += [tuple(map(float, line.split())) for line in tail.splitlines() if line.strip()]
    assert child.returncode == 128 + signal.SIGTERM
    with open(folder / "stopped_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics.message_count > 0
    # nothing buffered was lost: the last step written is at least the last one reported
    assert _last_odom_time(folder) >= progress[-1][1]


class FailingRecorder:
    """A BagRecorder whose disk fills after `good` observations."""

    def __init__(self, good):
        self.good, self.written, self.closed = good, 0, False

    def write_observation(self, obs, encoded=None):
        if self.written >= self.good:
            raise OSError(28, "No space left on device", "bag_0.mcap")
        self.written += 1

    def close(self):
        self.closed = True


def test_a_write_error_stops_the_threaded_recorder_visibly_and_close_never_hangs():
    import time as clock
    from kite_sim_ros.io.recorder import ThreadedRecorder
    inner = FailingRecorder(good=5)
    recorder = ThreadedRecorder(inner, max_queue=20)
    for k in range(200):
        recorder.write_observation(k)
    deadline = clock.monotonic() + 2.0
    while not recorder.failed and clock.monotonic() < deadline:
        clock.sleep(0.01)
    assert recorder.failed and "No space left" in str(recorder.error)
    assert inner.written == 5
    start = clock.monotonic()
    recorder.close()                                # before: blocked for ever on the full queue
    assert clock.monotonic() - start < 0.5 and inner.closed
    assert recorder.dropped == 200 - 5              # everything after the error, counted


def test_a_long_recording_is_split_into_files_read_back_as_one_bag(tmp_path):
    # the split bounds the writer's memory (it keeps every chunk's index until its file ends)
    from rosbags.highlevel import AnyReader
    folder = tmp_path / "split"
    with BagRecorder(folder, topics=["power"], flush_seconds=0.0, split_seconds=2.0) as bag:
        for k in range(251):                          # 5 s at 50 Hz
            bag.write("power", "std_msgs/msg/Float64", {"data": float(k)}, 0.02 * k)
    files = sorted(p.name for p in folder.glob("*.mcap"))
    assert files == ["split_0.mcap", "split_1.mcap", "split_2.mcap"]
    meta = yaml.safe_load((folder / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["relative_file_paths"] == files and meta["message_count"] == 251
    assert sum(f["message_count"] for f in meta["files"]) == 251
    with AnyReader([folder]) as reader:
        values = [reader.deserialize(d, c.msgtype).data for c, _, d in reader.messages()]
    assert values == [float(k) for k in range(251)]
