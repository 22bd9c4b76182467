"""CDR encoders of plain-data messages (io/messages.py) for the bags and the live node: each
type is compiled once into one Python function of `struct` packs, generated from the field tree
that rosbags parses out of the very ros2msg schema the bag declares for it
(messages.message_definition). Numeric arrays go in one piece (numpy's tobytes).

Why not a library's serializer as it is: mcap_ros2's dynamic serializer packs every array
element in Python (45 µs for an Odometry, whose two covariances are 72 doubles); rosbags'
generated serializers are fast but take its own message classes, and building those from plain
data cost as much as serializing them (a step's 33 topics: 134 + 113 µs). Compiled from plain
data the same step takes 68 µs. The bytes are rosbags' and mcap_ros2's to the byte
(test_recorder.py, every topic and fields the data leaves out); rclpy subscribers decode them
to the node's messages.

A field the data leaves out takes the default its .msg gives it (geometry_msgs/Quaternion's w 1;
messages.field_defaults), else its type's (0, "", false, an empty sequence, a zeroed array), as
the ROS message classes and mcap_ros2 do.

The layout (little-endian CDR, as rosbag2 writes it): a 4-byte encapsulation header, then each
primitive aligned to its size counted from the header's end; a string is a uint32 length with
its terminating NUL, the bytes and the NUL; a sequence a uint32 count and its elements, which
align only if there are any; a fixed array its elements alone.
"""
from __future__ import annotations

import struct
from functools import lru_cache
from typing import Callable

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .messages import field_defaults, message_definition

# CDR, little endian (encapsulation kind 0x0001), options 0
HEADER = b"\x00\x01\x00\x00"
# format character and size of each primitive with a numeric value
PRIMITIVES = {"bool": ("?", 1), "byte": ("B", 1), "char": ("B", 1), "int8": ("b", 1),
              "uint8": ("B", 1), "int16": ("h", 2), "uint16": ("H", 2), "int32": ("i", 4),
              "uint32": ("I", 4), "int64": ("q", 8), "uint64": ("Q", 8), "float32": ("f", 4),
              "float64": ("d", 8)}
# the numpy dtype of each, for arrays in one piece
ARRAY_DTYPES = {name: np.dtype("<" + c) for name, (c, _) in PRIMITIVES.items()}

_STORE = get_typestore(Stores.EMPTY)


def cdr_encoder(type_name: str) -> Callable[[dict], bytes]:
    """encode(message) -> the CDR bytes of a plain-data message of pkg/msg/Type."""
    return _compiled(type_name)


@lru_cache(maxsize=None)
def _registered(type_name: str) -> str:
    """The type and its dependencies registered from the bag's schema text (once)."""
    if type_name not in _STORE.types:
        _STORE.register(get_types_from_msg(message_definition(type_name), type_name))
    return type_name


@lru_cache(maxsize=None)
def _compiled(type_name: str) -> Callable[[dict], bytes]:
    source = _Generator().function(_registered(type_name))
    namespace = {"pack": struct.pack, "np": np, "ZEROS": bytes(8), "HEADER": HEADER,
                 "DTYPES": ARRAY_DTYPES}
    exec(compile(source, f"<cdr {type_name}>", "exec"), namespace)   # the source is ours
    encode = namespace["encode"]
    encode.__doc__ = f"The CDR bytes of a plain-data {type_name}."
    return encode


class _Generator:
    """Python source that appends one message's fields to `out` (a bytearray that starts with
    the header). Consecutive primitives whose alignment the first one's implies are one pack,
    their padding given as pad bytes; before anything else `out` is aligned at run time."""

    def __init__(self):
        self.lines: list[str] = []
        self.run: list[tuple[str, int, str]] = []   # (format, size, expression) to pack
        self.names = 0

    def function(self, type_name: str) -> str:
        self.lines = ["def encode(message):", "    out = bytearray(HEADER)"]
        self._message(type_name, "message", 1)
        self._flush(1)
        self.lines.append("    return bytes(out)")
        return "\n".join(self.lines) + "\n"

    def _local(self, expression: str, indent: int) -> str:
        """A new local variable holding `expression` (assigned before the pending run's pack,
        which does not read it)."""
        self.names += 1
        name = f"v{self.names}"
        self._emit(indent, f"{name} = {expression}")
        return name

    def _emit(self, indent: int, line: str) -> None:
        self.lines.append("    " * indent + line)

    def _align(self, indent: int, size: int) -> None:
        if size > 1:
            self._emit(indent, f"out += ZEROS[:(4 - len(out)) % {size}]")

    def _flush(self, indent: int) -> None:
        """Pack the pending run of primitives."""
        if not self.run:
            return
        offset, fmt = 0, "<"
        for char, size, _ in self.run:
            pad = -offset % size
            fmt += "x" * pad + char
            offset += pad + size
        self._align(indent, self.run[0][1])
        self._emit(indent, f"out += pack({fmt!r}, {', '.join(e for _, _, e in self.run)})")
        self.run = []

    def _message(self, type_name: str, data: str, indent: int) -> None:
        defaults = field_defaults(type_name)
        for field, (kind, detail) in _STORE.fielddefs[_registered(type_name)][1]:
            primitive = kind == Nodetype.BASE and detail[0] in PRIMITIVES
            default = defaults.get(field)
            if primitive and default is None:      # the type's own: 0 or false
                default = False if detail[0] == "bool" else 0
            value = f"{data}.get({field!r}, {default!r})"
            if kind == Nodetype.NAME:
                self._message(_registered(detail), self._local(f"{value} or {{}}", indent),
                              indent)
            elif kind == Nodetype.BASE and detail[0] == "string":
                self._string(self._local(f"({value} or '').encode()", indent), indent)
            elif primitive:
                self._primitive(detail[0], value, indent)
            elif kind == Nodetype.BASE:
                raise NotImplementedError(f"CDR of {detail[0]} fields")
            else:
                (element_kind, element_detail), length = detail
                self._array(kind == Nodetype.ARRAY, element_kind, element_detail, length,
                            self._local(value, indent), indent)

    def _primitive(self, name: str, expression: str, indent: int) -> None:
        char, size = PRIMITIVES[name]
        if self.run and size > self.run[0][1]:    # its padding depends on where the run began
            self._flush(indent)
        self.run.append((char, size, expression))

    def _string(self, encoded: str, indent: int) -> None:
        self._flush(indent)
        self._align(indent, 4)
        self._emit(indent, f"out += pack('<I', len({encoded}) + 1)")
        self._emit(indent, f"out += {encoded}")
        self._emit(indent, "out.append(0)")

    def _array(self, fixed: bool, element_kind, element_detail, length: int, items: str,
               indent: int) -> None:
        """A fixed array (`length` elements) or a sequence, held in the local `items`."""
        self._flush(indent)
        if element_kind == Nodetype.BASE and element_detail[0] in PRIMITIVES:
            name = element_detail[0]
            empty = f"np.zeros({length}, DTYPES[{name!r}])" if fixed else "()"
            self._emit(indent, f"{items} = np.asarray({empty} if {items} is None else {items}, "
                               f"DTYPES[{name!r}])")
            if fixed:
                self._emit(indent, f"if {items}.size != {length}: raise ValueError("
                                   f"f'a fixed array of {length} got {{{items}.size}}')")
            else:
                self._align(indent, 4)
                self._emit(indent, f"out += pack('<I', {items}.size)")
            self._emit(indent, f"if {items}.size:")
            self._align(indent + 1, PRIMITIVES[name][1])
            self._emit(indent + 1, f"out += {items}.tobytes()")
            return
        self._emit(indent, f"{items} = ([{{}}] * {length} if {items} is None else {items})"
                   if fixed else f"{items} = () if {items} is None else {items}")
        if not fixed:
            self._align(indent, 4)
            self._emit(indent, f"out += pack('<I', len({items}))")
        self.names += 1
        item = f"i{self.names}"
        self._emit(indent, f"for {item} in {items}:")
        if element_kind == Nodetype.BASE and element_detail[0] == "string":
            self._string(self._local(f"{item}.encode()", indent + 1), indent + 1)
        elif element_kind == Nodetype.NAME:
            self._message(_registered(element_detail), self._local(f"{item} or {{}}", indent + 1),
                          indent + 1)
            self._flush(indent + 1)
        else:
            raise NotImplementedError(f"CDR of arrays of {element_detail}")
