"""CDR encoders of plain-data messages (io/messages.py) for the bags, by rosbags' compiled
serializers: each type is registered from the very ros2msg schema the bag declares for it
(messages.message_definition), and its plain data converted to rosbags' message classes once
per message, numeric arrays as numpy arrays in one piece.

mcap_ros2's dynamic serializer packs every array element in Python: 45 µs for an Odometry
(its two covariances are 72 doubles), 0.33 ms for a step's 33 topics; this one writes the same
bytes (tested for every topic) in about two thirds of the time, a third for an Odometry.
A field the data leaves out takes the default its .msg gives it (geometry_msgs/Quaternion's
w 1; messages.field_defaults), else its type's (0, "", false, an empty sequence, a zeroed
array), as the ROS message classes and mcap_ros2 do.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .messages import field_defaults, message_definition

# the ROS primitive types rosbags takes as numpy arrays (strings stay lists)
ARRAY_DTYPES = {"bool": np.bool_, "byte": np.uint8, "char": np.uint8, "int8": np.int8,
                "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16, "int32": np.int32,
                "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64,
                "float32": np.float32, "float64": np.float64}

_STORE = get_typestore(Stores.EMPTY)


def cdr_encoder(type_name: str) -> Callable[[dict], bytes]:
    """encode(message) -> the CDR bytes of a plain-data message of pkg/msg/Type."""
    convert = _message_converter(_registered(type_name))
    encode = lambda message: bytes(_STORE.serialize_cdr(convert(message), type_name))  # noqa: E731
    encode({})       # rosbags generates a type's serializer on its first use, ~10 ms: now
    return encode


@lru_cache(maxsize=None)
def _registered(type_name: str) -> str:
    """The type and its dependencies registered from the bag's schema text (once)."""
    if type_name not in _STORE.types:
        _STORE.register(get_types_from_msg(message_definition(type_name), type_name))
    return type_name


@lru_cache(maxsize=None)
def _message_converter(type_name: str):
    cls = _STORE.types[type_name]
    defaults = field_defaults(type_name)
    fields = [(name, _field_converter(kind, detail, defaults.get(name)))
              for name, (kind, detail) in _STORE.fielddefs[type_name][1]]

    def convert(data=None):
        data = data or {}
        return cls(**{name: field(data[name]) if name in data else field()
                      for name, field in fields})
    return convert


def _field_converter(kind, detail, msg_default=None):
    """value -> the field's rosbags value; called without one, its default."""
    if kind == Nodetype.NAME:
        return _message_converter(detail)
    if kind == Nodetype.BASE:
        default = ({"string": "", "bool": False}.get(detail[0], 0) if msg_default is None
                   else msg_default)
        return lambda value=default: value
    (element_kind, element_detail), length = detail
    if element_kind == Nodetype.BASE and element_detail[0] in ARRAY_DTYPES:
        dtype = ARRAY_DTYPES[element_detail[0]]
        size = length if kind == Nodetype.ARRAY else 0
        empty = np.zeros(size, dtype) if msg_default is None else np.asarray(msg_default, dtype)
        return lambda value=None: empty.copy() if value is None else np.asarray(value, dtype)
    element = _field_converter(element_kind, element_detail)
    if kind == Nodetype.ARRAY:         # a fixed array of strings or messages
        return lambda value=None: ([element() for _ in range(length)] if value is None
                                   else [element(item) for item in value])
    return lambda value=None: [] if value is None else [element(item) for item in value]
