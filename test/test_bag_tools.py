"""Bags as the ROS tools read them: Foxglove's own libraries (tools/foxglove_check) and rosbags
decode every message of a recorded bag, of a killed one (indexed up to its last flush) and of
its repair (kite_bag recover), and of a bag with a reset in it; metadata.yaml field by field
against rosbag2's Jazzy format (version 9); kite_plot on all of them."""
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from foxglove import assert_foxglove_opens
from kite_sim_ros.analysis.bag_data import read_flight
from kite_sim_ros.cli import bag as kite_bag
from kite_sim_ros.cli import plot as kite_plot
from kite_sim_ros.control.commands import Inputs
from kite_sim_ros.io.bag_files import bag_files, read_file
from kite_sim_ros.io.messages import STATIC_TOPIC_TYPES, TOPIC_TYPES, absolute, type_hash
from kite_sim_ros.io.recorder import FLIGHT_STARTS, BagRecorder
from kite_sim_ros.model.atmosphere import Environment
from kite_sim_ros.sim.simulator import Simulator
from kite_sim_ros.sim.solvers import SolverSettings

HERE = Path(__file__).resolve().parent
STEP = 0.02


def _sim():
    return Simulator("ap2_thesis", environment=Environment(v_ref=35.0),
                     solver=SolverSettings(name="radau5ode"))


def _fly(sim, recorder, steps):
    for _ in range(steps):
        recorder.write_observation(sim.step(STEP, Inputs(aileron=0.03, winch_speed=1.0)))


@pytest.fixture(scope="module")
def reset_bag(tmp_path_factory):
    """Two flights in one bag: 30 steps, a reset, 20 steps; a recorded bag's first flight."""
    folder = tmp_path_factory.mktemp("bags") / "reset"
    sim = _sim()
    with BagRecorder(folder, flush_seconds=0.0) as recorder:   # a chunk every write
        recorder.write_observation(sim.observation)
        _fly(sim, recorder, 30)
        sim.reset()
        recorder.write_observation(sim.observation)
        _fly(sim, recorder, 20)
    return folder


@pytest.fixture(scope="module")
def killed_bag(tmp_path_factory):
    """A recording killed (SIGKILL) after several flushes."""
    folder = tmp_path_factory.mktemp("bags") / "killed"
    child = subprocess.Popen([sys.executable, str(HERE / "record_child.py"), str(folder), "0.25"],
                             stdout=subprocess.PIPE, text=True)
    start = None
    for line in child.stdout:
        wall, t = map(float, line.split())
        start = start or wall
        if t >= 1.0 and wall - start >= 1.5:
            break
    child.send_signal(signal.SIGKILL)
    child.wait()
    return folder


def _rosbags_messages(folder):
    """{topic: [(log time, decoded message)]} through rosbags."""
    out = {}
    with AnyReader([folder]) as reader:
        for connection, t, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (t, reader.deserialize(raw, connection.msgtype)))
    return out


def test_foxglove_and_rosbags_decode_every_message_of_a_bag_with_a_reset(reset_bag):
    path, = bag_files(reset_bag)
    report = assert_foxglove_opens(path)
    topics = {absolute(t) for t in {**TOPIC_TYPES, **STATIC_TOPIC_TYPES}}
    assert set(report["topics"]) == topics
    assert all(report["topics"][absolute(t)]["messages"] == 52 for t in TOPIC_TYPES)
    messages = _rosbags_messages(reset_bag)
    for topic, items in messages.items():
        times = [t for t, _ in items]
        assert times == sorted(set(times)), topic           # in time order, none twice
    # the second flight goes on one step after the first: stamps = log times throughout
    odom = messages["/odom"]
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in odom]
    assert stamps == [t for t, _ in odom]
    assert np.allclose(np.diff(stamps), STEP * 1e9, rtol=0, atol=1)
    info = yaml.safe_load((reset_bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["duration"]["nanoseconds"] == stamps[-1] - stamps[0]
    assert info["custom_data"][FLIGHT_STARTS] == f"0 {stamps[31]}"
    # the second flight starts where the first did: at the initial state
    first, second = odom[0][1].pose.pose.position, odom[31][1].pose.pose.position
    assert (first.x, first.y, first.z) == (second.x, second.y, second.z)


def test_kite_plot_draws_each_flight_of_a_bag_with_a_reset(reset_bag, tmp_path, capsys):
    flight = read_flight(reset_bag)
    assert len(flight.starts) == 2
    second = flight.flight(-1)
    t, _ = second["position"]
    assert len(t) == 21 and t[0] == pytest.approx(31 * STEP)
    assert kite_plot.main([str(reset_bag), "--out", str(tmp_path / "plots")]) == 0
    assert "holds 2 flights" in capsys.readouterr().out
    assert (tmp_path / "plots" / "summary.json").is_file()
    assert kite_plot.main([str(reset_bag), "--flight", "3", "--out", str(tmp_path)]) == 2


def test_a_killed_bag_is_indexed_to_its_last_flush_and_decodes(killed_bag):
    path, = bag_files(killed_bag)
    contents = read_file(path)
    with open(path, "rb") as f:
        assert not [m for m in make_reader(f).iter_metadata()]    # killed: never finished
    assert contents.complete and len(contents.messages) > 0    # the provisional summary ends it
    report = assert_foxglove_opens(path, indexed=True)
    assert sum(s["messages"] for s in report["topics"].values()) == len(contents.messages)
    assert report["index_missing_messages"] == 0
    # rosbags reads it through the provisional summary too
    assert sum(len(v) for v in _rosbags_messages(killed_bag).values()) == len(contents.messages)


def test_kite_bag_recover_finishes_a_killed_bag(killed_bag, tmp_path, capsys):
    out = tmp_path / "recovered"
    assert kite_bag.main(["recover", str(killed_bag), str(out)]) == 0
    path, = bag_files(out)
    contents = read_file(path)
    assert contents.complete
    killed = read_file(bag_files(killed_bag)[0])
    assert [(m.log_time, m.data) for m in contents.messages] == \
        [(m.log_time, m.data) for m in killed.messages]
    assert_foxglove_opens(path)
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.statistics.message_count == len(killed.messages)
    assert kite_bag.main(["info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "indexed" in text and "NOT indexed" not in text and "/odom" in text


def test_recover_keeps_the_whole_chunks_of_a_file_cut_anywhere(killed_bag, tmp_path):
    original = bag_files(killed_bag)[0].read_bytes()
    whole = read_file(bag_files(killed_bag)[0]).messages
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "cut_0.mcap").write_bytes(original[: len(original) * 2 // 3])   # mid-chunk
    contents = read_file(cut / "cut_0.mcap")
    assert contents.error and 0 < len(contents.messages) < len(whole)
    assert [m.data for m in contents.messages] == [m.data for m in whole[:len(contents.messages)]]
    out = tmp_path / "cut_recovered"
    assert kite_bag.main(["recover", str(cut), str(out)]) == 0
    assert_foxglove_opens(bag_files(out)[0])


def test_kite_plot_draws_a_killed_bag(killed_bag, tmp_path):
    # a killed writer leaves some topics a message ahead: the figures take the whole steps
    assert kite_plot.main([str(killed_bag), "--out", str(tmp_path)]) == 0
    flight = read_flight(killed_bag)
    lengths = {len(flight[name][0]) for name in ("position", "power", "winch/state",
                                                 "telemetry/airspeed")}
    assert len(lengths) == 1


# --- metadata.yaml against rosbag2's Jazzy format ------------------------------------------
# rosbag2_storage (Jazzy) yaml.hpp and qos.cpp: the fields of each record, and for version 9
# offered_qos_profiles as a sequence of profiles whose policies are names (rmw's strings).
BAG_FIELDS = {"version": int, "storage_identifier": str, "duration": dict, "starting_time": dict,
              "message_count": int, "topics_with_message_count": list, "compression_format": str,
              "compression_mode": str, "relative_file_paths": list, "files": list,
              "custom_data": dict, "ros_distro": str}
TOPIC_FIELDS = {"name": str, "type": str, "serialization_format": str,
                "offered_qos_profiles": list, "type_description_hash": str}
QOS_FIELDS = {"history": {"system_default", "keep_last", "keep_all", "unknown"},
              "depth": int,
              "reliability": {"system_default", "reliable", "best_effort", "unknown",
                              "best_available"},
              "durability": {"system_default", "transient_local", "volatile", "unknown",
                             "best_available"},
              "deadline": dict, "lifespan": dict,
              "liveliness": {"system_default", "automatic", "manual_by_topic", "unknown",
                             "best_available"},
              "liveliness_lease_duration": dict, "avoid_ros_namespace_conventions": bool}
FILE_FIELDS = {"path": str, "starting_time": dict, "duration": dict, "message_count": int}


def _fields(record: dict, spec: dict, where: str):
    assert set(record) == set(spec), where
    for key, kind in spec.items():
        if isinstance(kind, set):
            assert record[key] in kind, f"{where}.{key} = {record[key]!r}"
        else:
            assert type(record[key]) is kind, f"{where}.{key} is a {type(record[key]).__name__}"


def test_metadata_yaml_is_rosbag2_jazzy_version_9_field_by_field(reset_bag):
    info = yaml.safe_load((reset_bag / "metadata.yaml").read_text())
    assert list(info) == ["rosbag2_bagfile_information"]
    info = info["rosbag2_bagfile_information"]
    _fields(info, BAG_FIELDS, "bag")
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy"
    assert set(info["duration"]) == {"nanoseconds"}
    assert set(info["starting_time"]) == {"nanoseconds_since_epoch"}
    assert all(isinstance(v, str) for v in info["custom_data"].values())   # map<string, string>
    path, = bag_files(reset_bag)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        record = {m.name: m.metadata for m in reader.iter_metadata()}["rosbag2"]
    channels = {c.topic: c for c in summary.channels.values()}
    counts = {channels_id: n for channels_id, n in summary.statistics.channel_message_counts.items()}
    assert info["message_count"] == summary.statistics.message_count
    for entry in info["topics_with_message_count"]:
        assert set(entry) == {"topic_metadata", "message_count"}
        topic = entry["topic_metadata"]
        _fields(topic, TOPIC_FIELDS, topic["name"])
        channel = channels[topic["name"]]
        assert topic["type"] == summary.schemas[channel.schema_id].name
        assert topic["serialization_format"] == "cdr"
        assert entry["message_count"] == counts[channel.id]
        assert topic["type_description_hash"] == type_hash(topic["type"])
        assert topic["type_description_hash"].startswith("RIHS01_"), topic["type"]
        assert channel.metadata["topic_type_hash"] == topic["type_description_hash"]
        for profile in topic["offered_qos_profiles"]:
            _fields(profile, QOS_FIELDS, f"{topic['name']} QoS")
            for duration in ("deadline", "lifespan", "liveliness_lease_duration"):
                assert set(profile[duration]) == {"sec", "nsec"}
        # the channel's metadata carries the same profiles as one YAML text (rosbag2_storage_mcap)
        assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == \
            topic["offered_qos_profiles"]
    static = next(e["topic_metadata"] for e in info["topics_with_message_count"]
                  if e["topic_metadata"]["name"] == "/tf_static")
    assert static["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert info["relative_file_paths"] == [path.name]
    file_info, = info["files"]
    _fields(file_info, FILE_FIELDS, "file")
    assert file_info["message_count"] == info["message_count"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == summary.statistics.message_start_time
    assert info["duration"]["nanoseconds"] == (summary.statistics.message_end_time
                                               - summary.statistics.message_start_time)
    # the MCAP's own rosbag2 record is the same information
    assert yaml.safe_load(record["serialized_metadata"])["rosbag2_bagfile_information"] == info


@pytest.mark.parametrize("fraction", [0.1, 0.37, 0.5, 0.93, 0.999])
def test_a_file_cut_anywhere_reads_up_to_its_last_whole_chunk(killed_bag, tmp_path, fraction):
    original = bag_files(killed_bag)[0].read_bytes()
    whole = read_file(bag_files(killed_bag)[0]).messages
    path = tmp_path / "cut_0.mcap"
    path.write_bytes(original[: int(len(original) * fraction)])
    contents = read_file(path)                          # no exception, whatever the cut
    # the messages of the chunks before the cut (all of them, cut after the last chunk); an
    # error said unless the cut was in the summary, after the data's end
    assert [m.data for m in contents.messages] == [m.data for m in whole[:len(contents.messages)]]
    assert contents.complete or contents.error
    if len(contents.messages) < len(whole):
        assert contents.error and not contents.complete
    if fraction < 0.5:
        assert len(contents.messages) < len(whole)
