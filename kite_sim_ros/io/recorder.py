"""rosbag2-compatible MCAP recording (docs/design.md §4): a bag folder with `<name>_0.mcap` and
`metadata.yaml` in rosbag2's Jazzy format (version 9), profile ros2, ros2msg schemas, CDR
messages, log time = publish time = the message stamps, channel metadata `offered_qos_profiles`
and `topic_type_hash`, a `rosbag2` metadata record.

It streams: every `flush_seconds` (0.5 s) of wall time the open chunk is closed and written,
followed by a provisional summary (schemas, channels, statistics, chunk indexes) and footer that
the next write replaces, and metadata.yaml is rewritten; a process killed at any moment leaves a
bag that opens indexed, missing at most the last interval. With handle_signals, SIGINT/SIGTERM
only set `stop_requested` (io/signals.py): the loop that writes stops at its next step and
closes the bag (a second signal interrupts at once).
"""
from __future__ import annotations

import os
import shutil
import struct
import tempfile
import time
import zlib
from pathlib import Path

import yaml
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import DataEnd, Footer, SummaryOffset
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import MCAP0_MAGIC, CompressionType, Writer

from .cdr import cdr_encoder
from .messages import (STATIC_TOPIC_TYPES, TOPIC_TYPES, absolute, frame_prefix, message_definition,
                       observation_messages, static_messages, time_ns, topic_qos, type_hash)
from .signals import StopSignals

_INFINITE = {"sec": 9223372036, "nsec": 854775807}      # RMW_DURATION_INFINITE
METADATA_VERSION = 9


class _IndexedWriter(Writer):
    """mcap's Writer that can also produce, at any point between chunks, the summary and footer
    that finish() would write then: written after every flush, they leave the file indexed up to
    its last chunk while it grows (the next data overwrites them)."""

    def summary_tail(self, data_end: int) -> bytes:
        """DataEnd, summary, summary offsets, footer and magic for a data section ending at byte
        `data_end` (the same records as Writer.finish() at this moment)."""
        head = RecordBuilder()
        DataEnd(self._Writer__data_section_crc).write(head)
        summary_start = data_end + head.count
        summary, offsets = RecordBuilder(), []

        def group(opcode, records):
            begin = summary.count
            for record in records:
                record.write(summary)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin,
                                         group_length=summary.count - begin))

        group(Opcode.SCHEMA, self._Writer__schemas.values())
        group(Opcode.CHANNEL, self._Writer__channels.values())
        group(Opcode.STATISTICS, [self._Writer__statistics])
        group(Opcode.CHUNK_INDEX, self._Writer__chunk_indices)
        group(Opcode.METADATA_INDEX, self._Writer__metadata_indexes)
        offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        body = summary.end()
        # the footer's CRC covers the summary and the footer's fields before it (MCAP spec)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offset_start),
                         zlib.crc32(body))
        tail = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=offset_start,
               summary_crc=crc).write(tail)
        return head.end() + body + tail.end() + MCAP0_MAGIC


class _SealedFile:
    """The stream the MCAP writer writes to: bytes are held until flush(), then written to the
    file in one call together with the writer's provisional summary, which the next flush
    overwrites."""

    def __init__(self, path: Path):
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._pending = bytearray()
        self._position = 0        # bytes the writer has produced
        self._on_disk = 0         # of those, written to the file (the summary follows them)
        self.writer: _IndexedWriter | None = None

    def write(self, data) -> int:
        self._pending += data
        self._position += len(data)
        return len(data)

    def tell(self) -> int:
        return self._position

    def flush(self, summary: bool = True) -> None:
        tail = self.writer.summary_tail(self._position) if summary and self.writer else b""
        data = bytes(self._pending) + tail
        os.pwrite(self._fd, data, self._on_disk)
        self._on_disk += len(self._pending)
        os.ftruncate(self._fd, self._on_disk + len(tail))
        self._pending.clear()

    def close(self) -> None:
        self.flush(summary=False)         # the writer's own summary and footer end the file
        os.close(self._fd)


def _duration(ns: int) -> dict:
    return {"nanoseconds": int(ns)}


def _yaml(data) -> str:
    """YAML text as rosbag2 reads it, by libyaml (five times faster than PyYAML's own dumper:
    metadata.yaml is rewritten twice a second while the node flies)."""
    return yaml.dump(data, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper), sort_keys=False)


def qos_profiles(topic: str) -> list:
    """The offered_qos_profiles of a topic (io/messages.topic_qos) as rosbag2 (Jazzy, metadata
    version 9) writes them: policies by name, infinite durations as 2^63 - 1 ns."""
    qos = topic_qos(topic)
    return [{"history": "keep_last", "depth": qos.depth, "reliability": "reliable",
             "durability": "transient_local" if qos.transient_local else "volatile",
             "deadline": _INFINITE, "lifespan": _INFINITE, "liveliness": "automatic",
             "liveliness_lease_duration": _INFINITE, "avoid_ros_namespace_conventions": False}]


class _BagFile:
    """One MCAP file of a bag: its stream, writer, registered schemas and channels, and what it
    holds (messages, first and last log time)."""

    def __init__(self, path: Path):
        self.path = path
        self.stream = _SealedFile(path)
        self.writer = self.stream.writer = _IndexedWriter(self.stream,
                                                          compression=CompressionType.ZSTD)
        self.writer.start(profile="ros2", library="kite_sim_ros")
        self.schemas, self.channels = {}, {}
        self.count, self.first, self.last = 0, None, None

    def channel(self, topic: str, type_name: str, text: str, qos: list) -> int:
        if topic not in self.channels:
            if type_name not in self.schemas:
                self.schemas[type_name] = self.writer.register_schema(
                    type_name, SchemaEncoding.ROS2, text.encode())
            # as rosbag2's MCAP storage has them: the profiles as one YAML text, the type's hash
            self.channels[topic] = self.writer.register_channel(
                topic, MessageEncoding.CDR, self.schemas[type_name],
                {"offered_qos_profiles": _yaml(qos),
                 "topic_type_hash": type_hash(type_name)})
        return self.channels[topic]

    def add(self, channel: int, stamp: int, data: bytes, sequence: int) -> None:
        self.writer.add_message(channel, log_time=stamp, data=data, publish_time=stamp,
                                sequence=sequence)
        self.count += 1
        self.first = stamp if self.first is None else self.first
        self.last = stamp

    def info(self, root: Path) -> dict:
        start = self.first or 0
        return {"path": self.path.relative_to(root).as_posix(),
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": _duration((self.last - self.first) if self.first is not None else 0),
                "message_count": self.count}

    def finish(self, metadata: dict) -> None:
        self.writer.add_metadata("rosbag2", {"serialized_metadata": _yaml(metadata)})
        self.writer.finish()
        self.stream.close()


# custom_data keys: the log times (ns, space separated) at which each flight of the bag begins,
# and what flew: kite_sim_ros.scenario, .description, .kite, .wind (docs/design.md §4)
FLIGHT_STARTS = "kite_sim_ros.flight_starts_ns"
INFO_PREFIX = "kite_sim_ros."
INFO_KEYS = ("scenario", "description", "kite", "wind")


def flight_info(custom_data: dict) -> dict:
    """{scenario, description, kite, wind} of a bag's custom_data (what is there)."""
    return {key: str(custom_data[INFO_PREFIX + key]) for key in INFO_KEYS
            if INFO_PREFIX + key in custom_data}


def info_data(**info) -> dict:
    """custom_data entries of a flight's scenario, description, kite and wind (text)."""
    return {INFO_PREFIX + key: str(value) for key, value in info.items() if key in INFO_KEYS}
DEFAULT_STEP_NS = 20_000_000


class BagRecorder:
    """Records messages (plain data) into a rosbag2 MCAP bag folder. A folder that already
    holds files is refused (FileExistsError, as `ros2 bag record` refuses it) unless
    `overwrite`; one that cannot be made or written raises the OSError at once.

    Time in a bag is the recording's: when the simulation time goes back (a reset), the next
    flight is recorded from one step after the last, its stamps and log times alike, so that
    every channel stays in time order; custom_data lists where each flight begins.

    The bag is split into files of `split_seconds` of log time each (`<name>_0.mcap`,
    `<name>_1.mcap`, ... as rosbag2's --max-bag-duration does): an MCAP writer keeps every
    chunk's index until it finishes its file, 20 MB an hour at two chunks a second, so a long
    recording's memory is bounded by one file's. Each file starts with /tf_static."""

    def __init__(self, folder, topics=None, namespace: str = "", flush_seconds: float = 0.5,
                 handle_signals: bool = False, overwrite: bool = False,
                 split_seconds: float = 600.0, prefix: str | None = None,
                 custom_data: dict | None = None):
        self.folder = Path(folder)
        if self.folder.is_dir() and any(self.folder.iterdir()) and not overwrite:
            raise FileExistsError(f"{self.folder}: the folder exists and is not empty (a bag is "
                                  "never overwritten unasked: give another folder, or overwrite)")
        made = not self.folder.exists()
        self.folder.mkdir(parents=True, exist_ok=True)
        self.topics = None if topics in (None, "all") else set(topics)
        self.namespace = namespace.rstrip("/")
        self.prefix = frame_prefix(self.namespace) if prefix is None else prefix
        self.flush_seconds, self.split_ns = flush_seconds, int(split_seconds * 1e9)
        self._encoders, self._counts, self._finished, self._qos = {}, {}, [], {}
        self._first = self._last = None
        self._offset_ns, self._step_ns, self.flight_starts = 0, DEFAULT_STEP_NS, [0]
        self._static_written = False
        self.custom_data = dict(custom_data or {})
        try:
            self._file = _BagFile(self._file_path(0))
            self._write_metadata()
        except OSError:
            if made:                       # nothing half-written: no empty folder left behind
                shutil.rmtree(self.folder, ignore_errors=True)
            raise
        for topic, type_name in {**STATIC_TOPIC_TYPES, **TOPIC_TYPES}.items():
            if self.topics is None or topic in self.topics or topic in STATIC_TOPIC_TYPES:
                self._encoder(type_name)    # their serializers made now, not in the first step
        self._last_flush = time.monotonic()
        self.closed = False
        self.signals = StopSignals() if handle_signals else None

    def _file_path(self, index: int) -> Path:
        return self.folder / f"{self.folder.name}_{index}.mcap"

    @property
    def stop_requested(self) -> int:
        """The signal that asked to stop (with handle_signals), 0 for none."""
        return self.signals.requested if self.signals is not None else 0

    def _encoder(self, type_name: str):
        if type_name not in self._encoders:
            text = message_definition(type_name)
            self._encoders[type_name] = (text, cdr_encoder(type_name))
        return self._encoders[type_name]

    def log_time(self, t: float) -> int:
        """The bag's time (ns) of simulation time t: t itself until the first reset, then
        shifted so that the bag's time goes on."""
        ns = time_ns(t) + self._offset_ns
        if self._last is not None:
            if ns < self._last:                   # time went back: the next flight
                start = self._last + self._step_ns
                self._offset_ns += start - ns
                self.flight_starts.append(start)
                return start
            if ns > self._last:
                self._step_ns = ns - self._last
        return ns

    def write(self, topic: str, type_name: str, message: dict, t: float) -> None:
        """One message at simulation time t (s); a relative topic gets the namespace."""
        if not self.closed:
            self._write(topic, type_name, message, self.log_time(t))

    def _write(self, topic: str, type_name: str, message: dict, stamp: int) -> None:
        if self.topics is not None and topic not in self.topics:
            return
        text, encode = self._encoder(type_name)
        self.write_serialized(absolute(topic, self.namespace), type_name, encode(message), stamp, text)

    def write_serialized(self, topic: str, type_name: str, data: bytes, stamp: int,
                         definition: str, qos: list | None = None) -> None:
        """One CDR message under its full topic name at log time `stamp` (ns), its type
        defined by `definition` (ros2msg), its publisher's QoS `qos` (rosbag2's profiles;
        default: what kite_sim offers on it)."""
        if topic not in self._qos:
            self._qos[topic] = qos or qos_profiles(topic)
        channel = self._file.channel(topic, type_name, definition, self._qos[topic])
        sequence = self._counts.get(topic, (type_name, 0))[1]
        self._file.add(channel, stamp, data, sequence)
        self._counts[topic] = (type_name, sequence + 1)
        self._first = stamp if self._first is None else self._first
        self._last = max(stamp, self._last if self._last is not None else stamp)
        if time.monotonic() - self._last_flush >= self.flush_seconds:
            self.flush()

    def write_observation(self, obs, encoded: dict | None = None) -> None:
        """Every topic of docs/design.md §2 that an Observation carries (and /tf_static first
        in each file). `encoded`: its topics already in CDR ({topic: bytes}, as the live node
        publishes them: observation_messages stamped with the observation's time, frames
        prefixed as this bag's), written as they are; after a reset, when the bag's stamps run
        on from the last flight's, built again from the observation."""
        if self.closed:
            return
        stamp = self.log_time(obs.time)
        t = stamp * 1e-9
        if not self._static_written:
            self._static_written = True
            for topic, message in static_messages(prefix=self.prefix, t=t).items():
                self._write(topic, STATIC_TOPIC_TYPES[topic], message, stamp)
        if encoded is not None and stamp == time_ns(obs.time):
            for topic, data in encoded.items():
                if self.topics is None or topic in self.topics:
                    type_name = TOPIC_TYPES[topic]
                    self.write_serialized(absolute(topic, self.namespace), type_name, data,
                                          stamp, self._encoder(type_name)[0])
            return
        for topic, message in observation_messages(obs, prefix=self.prefix, t=t,
                                                   topics=self.topics).items():
            self._write(topic, TOPIC_TYPES[topic], message, stamp)

    def flush(self) -> None:
        """Close the open chunk, write it behind a provisional summary, refresh metadata.yaml;
        start the next file once this one holds split_seconds."""
        f = self._file
        if f.first is not None and f.last - f.first >= self.split_ns:
            f.finish(self.metadata())
            self._finished.append(f.info(self.folder))
            self._file = _BagFile(self._file_path(len(self._finished)))
            self._static_written = False
        else:
            f.writer.flush()
        self._write_metadata()
        self._last_flush = time.monotonic()

    def metadata(self) -> dict:
        """rosbag2's bag information (metadata.yaml, and the `rosbag2` record of each MCAP)."""
        count = sum(c for _, c in self._counts.values())
        start = self._first or 0
        duration = (self._last - self._first) if self._first is not None else 0
        topics = [{"topic_metadata": {"name": name, "type": type_name,
                                      "serialization_format": "cdr",
                                      "offered_qos_profiles": self._qos[name],
                                      "type_description_hash": type_hash(type_name)},
                   "message_count": n} for name, (type_name, n) in self._counts.items()]
        files = self._finished + [self._file.info(self.folder)]
        custom = dict(self.custom_data)
        if len(self.flight_starts) > 1:
            custom[FLIGHT_STARTS] = " ".join(map(str, self.flight_starts))
        return {"rosbag2_bagfile_information": {
            "version": METADATA_VERSION, "storage_identifier": "mcap",
            "duration": _duration(duration), "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count, "topics_with_message_count": topics,
            "compression_format": "", "compression_mode": "",
            "relative_file_paths": [f["path"] for f in files], "files": files,
            "custom_data": custom, "ros_distro": "jazzy"}}

    def _write_metadata(self) -> None:
        text = _yaml(self.metadata())
        with tempfile.NamedTemporaryFile("w", dir=self.folder, delete=False, suffix=".tmp") as f:
            f.write(text)
        os.chmod(f.name, 0o644)
        os.replace(f.name, self.folder / "metadata.yaml")

    def close(self) -> None:
        """Finish the MCAP (summary, indexes, footer) and the final metadata.yaml."""
        if self.closed:
            return
        self.closed = True
        self._file.finish(self.metadata())
        self._write_metadata()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class ThreadedRecorder:
    """A BagRecorder fed through a queue by a worker thread, so that converting, encoding,
    compressing and writing never delay the caller's step (the live node's 50 Hz schedule).

    A write error (a full or vanished disk) stops the worker: `error` holds it at once, and
    everything queued then or later is counted in `dropped`; what was written before it stays
    in the bag (flushed every flush_seconds). close() never blocks for longer than its timeout."""

    def __init__(self, recorder: BagRecorder, max_queue: int = 3000):
        import queue
        import threading
        self.recorder = recorder
        self._queue = queue.Queue(maxsize=max_queue)
        self.dropped = 0
        self.error: Exception | None = None
        self._thread = threading.Thread(target=self._run, name="bag-recorder", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            step = self._queue.get()
            if step is None:
                return
            try:
                self.recorder.write_observation(*step)
            except Exception as e:          # OSError above all: the disk; never a silent stop
                self.error = e
                self.dropped += 1 + self._drain()
                return

    def _drain(self) -> int:
        """Empty the queue (after the worker stopped); how many observations it held."""
        import queue
        count = 0
        while True:
            try:
                if self._queue.get_nowait() is not None:
                    count += 1
            except queue.Empty:
                return count

    @property
    def failed(self) -> bool:
        return self.error is not None

    def write_observation(self, obs, encoded: dict | None = None) -> None:
        """Queue an observation (and its topics in CDR, BagRecorder.write_observation); counted
        as dropped if the writer failed or fell a minute behind."""
        import queue
        if self.error is not None:
            self.dropped += 1
            return
        try:
            self._queue.put_nowait((obs, encoded))
        except queue.Full:
            self.dropped += 1

    def close(self, timeout: float = 1.5) -> None:
        """Write what is queued (within `timeout` s), then finish the bag; after a write error,
        finish what the disk still takes and return."""
        import queue
        if self._thread.is_alive():
            try:
                self._queue.put(None, timeout=timeout)
            except queue.Full:
                pass
            self._thread.join(timeout)
        if self._thread.is_alive():         # still writing: the rest is lost, and counted
            self.dropped += self._queue.qsize()
            return
        self.dropped += self._drain()       # queued after the worker stopped
        try:
            self.recorder.close()
        except Exception as e:
            self.error = self.error or e
