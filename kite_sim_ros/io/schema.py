"""Build frozen dataclasses from parsed YAML, with one clear error naming the file and the field.

The bounds come from the dataclasses' field metadata (gt, ge, lt, le, choices), so every file
format (YAML, the thesis' text format, scenarios) is validated by the same rules. Nothing is
half-built: the dataclass is created only after every field has been checked.
"""
from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path


class ConfigError(ValueError):
    """A configuration file is wrong; names the file, the field and (where known) the line."""

    def __init__(self, path, field: str, message: str, line: int | None = None):
        self.path, self.field, self.line = str(path), field, line
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {field}: {message}")


_BOUND_TEXT = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
_BOUND_TEST = {"gt": lambda v, b: v > b, "ge": lambda v, b: v >= b,
               "lt": lambda v, b: v < b, "le": lambda v, b: v <= b}


def _check_bounds(value, metadata, path, name):
    for key, bound in metadata.items():
        if key in _BOUND_TEST and not _BOUND_TEST[key](value, bound):
            raise ConfigError(path, name, f"must be {_BOUND_TEXT[key]} {bound} (got {value})")
    choices = metadata.get("choices")
    if choices is not None and value not in choices:
        raise ConfigError(path, name, f"must be one of {', '.join(map(str, choices))} (got {value!r})")


def _convert(tp, value, metadata, path, name):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(tp) if a is not type(None)]
        optional = len(options) < len(typing.get_args(tp))
        if value is None or (optional and value == "none"):
            if optional:
                return None
            raise ConfigError(path, name, "must not be empty")
        if len(options) > 1:                      # e.g. str | tuple: the first that fits
            for option in options:
                try:
                    return _convert(option, value, metadata, path, name)
                except ConfigError:
                    continue
            raise ConfigError(path, name, f"has the wrong type (got {value!r})")
        return _convert(options[0], value, metadata, path, name)
    if dataclasses.is_dataclass(tp):
        return build(tp, value, path, prefix=name)
    if tp is tuple or origin is tuple:
        args = typing.get_args(tp)
        item = args[0] if args else float        # tuple[X, ...]; a bare tuple holds numbers
        if not isinstance(value, (list, tuple)):
            raise ConfigError(path, name, f"must be a list (got {value!r})")
        if "length" in metadata and len(value) != metadata["length"]:
            raise ConfigError(path, name, f"must hold {metadata['length']} values (got {len(value)})")
        per_item = {k: v for k, v in metadata.items() if k != "length"}   # bounds hold per item
        return tuple(_convert(item, v, per_item, path, f"{name}[{i}]") for i, v in enumerate(value))
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, name, f"must be a number (got {value!r})")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(path, name, f"must be finite (got {value})")
    elif tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, name, f"must be a whole number (got {value!r})")
    elif tp is str:
        if not isinstance(value, str):
            raise ConfigError(path, name, f"must be text (got {value!r})")
    elif tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, name, f"must be true or false (got {value!r})")
    _check_bounds(value, metadata, path, name)
    return value


def nest_dotted(flat: dict) -> dict:
    """{"a.b": 1, "a.c": 2} → {"a": {"b": 1, "c": 2}}: dotted names into nested mappings."""
    tree: dict = {}
    for dotted, value in flat.items():
        node = tree
        *parents, leaf = dotted.split(".")
        for key in parents:
            node = node.setdefault(key, {})
        node[leaf] = value
    return tree


def assignments(items) -> dict:
    """["a.b=1", "c=x"] → {"a": {"b": 1}, "c": "x"}: command-line overrides, each value read as
    YAML; raises ValueError on an item that is not KEY=VALUE."""
    import yaml
    flat = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{item!r}: give KEY=VALUE (a dotted key, a YAML value)")
        flat[key.strip()] = yaml.safe_load(value)
    return nest_dotted(flat)


def merged(base: dict, overrides: dict) -> dict:
    """`base` with the keys of `overrides` replaced, nested mappings key by key."""
    out = dict(base)
    for key, value in overrides.items():
        nested = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = merged(out[key], value) if nested else value
    return out


def build(cls, data, path: str | Path, prefix: str = ""):
    """An instance of dataclass `cls` from a mapping; raises ConfigError on the first bad field."""
    if not isinstance(data, dict):
        raise ConfigError(path, prefix or "<top level>", f"must be a mapping (got {data!r})")
    fields = [f for f in dataclasses.fields(cls) if f.init]
    known = {f.name for f in fields}
    unknown = sorted(set(map(str, data)) - known)
    if unknown:
        where = f"{prefix}.{unknown[0]}" if prefix else unknown[0]
        raise ConfigError(path, where, f"unknown key (known: {', '.join(sorted(known))})")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in fields:
        name = f"{prefix}.{f.name}" if prefix else f.name
        if f.name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(path, name, "missing")
            continue
        kwargs[f.name] = _convert(hints[f.name], data[f.name], f.metadata, path, name)
    return cls(**kwargs)
