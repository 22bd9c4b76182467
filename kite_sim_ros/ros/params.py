"""ROS parameters from a frozen dataclass: each field (nested dataclasses give dotted names, as
`axis.aileron`) is declared with its default, read back and validated by io/schema, so a bad
value fails with the node's name and the field, as a bad config file does."""
from __future__ import annotations

import dataclasses
import typing

from ..io.schema import build, nest_dotted


def _defaults(cls, prefix=""):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        name = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(hints[f.name]):
            yield from _defaults(hints[f.name], name + ".")
        else:
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            yield name, list(default) if isinstance(default, tuple) else default


def declare_settings(node, cls):
    """Declare cls's fields as parameters of node and build cls from their values
    (raises io.schema.ConfigError naming '<node> parameters' and the field)."""
    values = {}
    for name, default in _defaults(cls):
        node.declare_parameter(name, default)
        values[name] = node.get_parameter(name).value
    return build(cls, nest_dotted(values), f"{node.get_name()} parameters")
